# npe2 manifest of labkit's napari plugin (entry point "napari.manifest" in pyproject.toml)
name: labkit
display_name: labkit
contributions:
  commands:
    - id: labkit.get_reader
      python_name: labkit.interop.napari:get_reader
      title: Open a labkit analysis or beads folder
  readers:
    - command: labkit.get_reader
      filename_patterns: ["*"]
      accepts_directories: true
