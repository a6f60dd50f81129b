"""Hostile inputs of issue 18, one row per case: the command (or library call) and what must happen.

Each CLI row runs the command in-process from a scratch folder with the bundled data
(``sample_data/``, ``protocols/``) and asserts one of

* ``ERR``: exit status 2 and exactly one line, ``labkit: error: ...``, naming the input
  (every word of ``words`` appears in it), no traceback, and the output folder either
  absent (or as it was before) and no temporary sibling left;
* ``OK``: exit status 0 and a correct result (checked by the row's own ``check``).

Each API row calls a public function and asserts a :class:`labkit.errors.LabkitError`
whose message names the Python argument, or a finite, in-range result.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import tifffile
from click.testing import CliRunner

from labkit.cli import main
from labkit.errors import LabkitError

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "sample_data"
PROTO_NC = str(DATA / "protocol_nc.yaml")
DISK = str(ROOT / "protocols" / "sephadex_g50f_disk.yaml")
NC = str(DATA / "nc.tif")
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


# -- scratch folder ---------------------------------------------------------------------------------------------

def _disk(shape):
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return (((yy - shape[0] / 2) ** 2 + (xx - shape[1] / 2) ** 2) < (min(shape) / 3) ** 2).astype(np.float32)


def _stack(path, fill, n=3, shape=(64, 64)):
    """A float32 stack of ``n`` frames, every pixel ``fill`` (or ``fill(frames)`` edits a disk stack)."""
    frames = np.repeat(_disk(shape)[None] * 200 + 20, n, axis=0)
    if callable(fill):
        fill(frames)
    else:
        frames[:] = fill
    tifffile.imwrite(path, frames.astype(np.float32))
    return str(path)


def _one_inf(frames):
    frames[1, 3, 3] = np.inf


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    d = tmp_path_factory.mktemp("hostile")
    s = {"d": d}
    s["zeros"] = _stack(d / "zeros.tif", 0.0)
    s["constant"] = _stack(d / "constant.tif", 7.0)
    s["nan"] = _stack(d / "nan.tif", np.nan)
    s["inf1"] = _stack(d / "inf1.tif", _one_inf)
    s["strip"] = _stack(d / "strip.tif", 50.0, shape=(1, 20000))      # 1 x 20000 px frames
    s["tall"] = _stack(d / "tall.tif", 50.0, shape=(20000, 2))        # 20000 x 2 px frames
    hyper = np.zeros((4, 3, 2, 32, 32), np.uint8)                      # T, Z, C
    tifffile.imwrite(d / "hyper.tif", hyper, imagej=True, metadata={"axes": "TZCYX"})
    s["hyper"] = str(d / "hyper.tif")
    u16 = np.repeat(_disk((64, 64))[None] * 3000 + 200, 3, axis=0).astype(np.uint16)   # a (3, Y, X) uint16 stack
    tifffile.imwrite(d / "u16.tif", u16)
    s["u16"] = str(d / "u16.tif")
    tifffile.imwrite(d / "whole.tif", np.full((6, 64, 64), 9, np.uint8))
    raw = (d / "whole.tif").read_bytes()
    (d / "trunc.tif").write_bytes(raw[: len(raw) // 2])                # an uncompressed TIFF cut in half
    s["trunc"] = str(d / "trunc.tif")
    text = Path(DISK).read_text()
    for name, old_text, new_text in (("mono_inf", "monolayers: 1 ", "monolayers: .inf "),
                                     ("h_inf", "h_um_s: 0.9 ", "h_um_s: .inf "),
                                     ("M_huge", "monolayers: 1 ", "monolayers: 1\n  M: 1e300\n ")):
        assert old_text in text
        (d / f"{name}.yaml").write_text(text.replace(old_text, new_text, 1))
        s[name] = str(d / f"{name}.yaml")
    (d / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    (d / "latin1.yaml").write_bytes("name: caf\xe9\n".encode("latin-1"))
    (d / "deep.yaml").write_text("[" * 100_000 + "]" * 100_000)
    for k in ("binary", "latin1", "deep"):
        s[k] = str(d / f"{k}.yaml")
    (d / "plot.tif").write_bytes(b"an image stack")
    s["plot_tif"] = str(d / "plot.tif")
    # an analysed experiment (4 frames of the NC sample) for report and -o cases
    an = d / "an"
    r = CliRunner().invoke(main, ["analyze", NC, "--protocol", PROTO_NC, "--frames", "0:4", "--overlays", "0",
                                  "--workers", "1", "-o", str(an)])
    assert r.exit_code == 0, r.output
    s["an"] = str(an)
    # a folder of images as the input (for -o equal to the input folder)
    imgs = d / "imgs"
    imgs.mkdir()
    with tifffile.TiffFile(NC) as tf:
        for i in range(3):
            tifffile.imwrite(imgs / f"f{i:03d}.tif", tf.pages[i].asarray())
    s["imgs"] = str(imgs)
    # a read-only folder to write into
    ro = d / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    immutable = IS_ROOT and subprocess.run(["chattr", "+i", str(ro)], capture_output=True).returncode == 0
    s["ro"] = str(ro)
    s["ro_works"] = not IS_ROOT or immutable                          # root writes through 0o555; not through +i
    yield s
    if immutable:
        subprocess.run(["chattr", "-i", str(ro)], check=True)
    ro.chmod(0o755)


def _fill(args, s):
    return [a.format(**{k: str(v) for k, v in s.items()}) for a in args]


def _siblings(out: Path) -> set[str]:
    return {p.name for p in out.parent.iterdir() if p.name.startswith(out.name)} if out.parent.exists() else set()


# -- CLI rows ---------------------------------------------------------------------------------------------------

ERR, OK = "error", "ok"
RO = ["cannot write into", "permission denied"]                     # labkit._atomic.check_writable
ANALYZE = ["analyze", NC, "--frames", "0:3", "--overlays", "0", "--workers", "1"]

CLI = [
    # (id, args, expect, words naming the input, out folder relative to scratch, xfail reason)
    ("close-px negative", [*ANALYZE, "--close-px", "-3", "-o", "{d}/o1"], ERR, ["--close-px"], "o1", None),
    ("close-px huge", [*ANALYZE, "--close-px", "100000", "-o", "{d}/o2"], ERR, ["--close-px"], "o2", None),
    ("min-crack-deg negative", [*ANALYZE, "--min-crack-deg", "-1", "-o", "{d}/o3"], ERR, ["--min-crack-deg"], "o3",
     None),
    ("min-crack-deg nan", [*ANALYZE, "--min-crack-deg", "nan", "-o", "{d}/o4"], ERR, ["--min-crack-deg"], "o4",
     None),
    ("pixel-size inf", [*ANALYZE, "--pixel-size", "inf", "-o", "{d}/o5"], ERR, ["--pixel-size"], "o5", None),
    ("workers 0", [*ANALYZE[:-2], "--workers", "0", "-o", "{d}/o6"], ERR, ["--workers"], "o6", None),
    ("overlays -1", ["analyze", NC, "--overlays", "-1", "-o", "{d}/o7"], ERR, ["--overlays"], "o7", None),
    ("stack all zeros", ["analyze", "{zeros}", "--pixel-size", "7.44", "--interval", "85", "--workers", "1",
                         "-o", "{d}/o8"], ERR, ["zeros.tif"], "o8", None),
    ("stack constant", ["analyze", "{constant}", "--pixel-size", "7.44", "--interval", "85", "--workers", "1",
                        "-o", "{d}/o9"], ERR, ["constant.tif"], "o9", None),
    ("stack all nan", ["analyze", "{nan}", "--pixel-size", "7.44", "--interval", "85", "--workers", "1",
                       "-o", "{d}/o10"], ERR, ["nan.tif"], "o10", None),
    ("analyze into a read-only folder", [*ANALYZE, "-o", "{ro}/out"], ERR, RO, "ro/out", None),
    ("-o equal to the input folder", ["analyze", "{imgs}", "--pixel-size", "7.44", "--interval", "85",
                                      "--overlays", "0", "--workers", "1", "-o", "{imgs}", "--overwrite"],
     ERR, ["imgs", "holds the input"], None, None),
    ("-o a file", [*ANALYZE, "-o", NC], ERR, ["nc.tif"], None, None),
    ("channel red", [*ANALYZE, "--channel", "red", "-o", "{d}/o11"], ERR, ["--channel", "red"], "o11", None),
    ("predict --plot p.xyz", ["predict", "--S", "1.4", "--Bi", "10", "--delta-wet", "0.22", "--f", "0.3",
                              "--plot", "{d}/p.xyz"], ERR, ["p.xyz", ".png"], "p.xyz", None),
    ("predict --plot into a read-only folder", ["predict", "--S", "1.4", "--Bi", "10", "--delta-wet", "0.22",
                                                "--f", "0.3", "--plot", "{ro}/p.png"], ERR, RO, "ro/p.png",
     None),
    # Bi = inf is the limit of instant drying at the periphery: above every border, so IC (Eq. 15)
    ("predict --Bi inf --plot", ["predict", "--S", "1.4", "--Bi", "inf", "--delta-wet", "0.22", "--f", "0.3",
                                 "--plot", "{d}/inf.png"], OK, ["Predicted regime: IC", "inf.png"], None, None),
    # S = 1e308 lies above S_IC (Eq. 14) whatever f: IC, and every border printed is finite
    ("predict 1e308", ["predict", "--S", "1e308", "--Bi", "1e308", "--delta-wet", "0.22", "--f", "1e308"],
     OK, ["Predicted regime: IC"], None, None),
    ("simulate --Bi inf", ["simulate", "--S", "1.4", "--Bi", "inf", "--delta-wet", "0.22", "-o", "{d}/s1"],
     ERR, ["--Bi"], "s1", None),
    ("simulate --M 100000000", ["simulate", "--S", "1.4", "--Bi", "1", "--delta-wet", "0.22", "--M", "100000000",
                                "-o", "{d}/s2"], ERR, ["--M"], "s2", None),
    ("simulate --frames 0", ["simulate", "--S", "1.4", "--Bi", "1", "--delta-wet", "0.22", "--frames", "0",
                             "-o", "{d}/s3"], ERR, ["--frames"], "s3", None),
    ("simulate into a read-only folder", ["simulate", "--S", "1.4", "--Bi", "1", "--delta-wet", "0.22",
                                          "-o", "{ro}/s"], ERR, RO, "ro/s", None),
    ("precompression out of range", ["precompression", "500", "20", "--bead-radius-um", "67"], ERR,
     ["delta_wet"], None, None),
    ("precompression 1e308 --json", ["precompression", "1e308", "1e308", "--bead-radius-um", "1e-308", "--json"],
     ERR, ["bead"], None, None),
    ("friction bead radius inf", ["friction", "--mass-g", "1", "--angle-deg", "20", "--contact-area-mm2", "5",
                                  "--bead-radius-um", "inf"], ERR, ["--bead-radius-um"], None, None),
    ("report truncated timeseries.csv", ["report", "{d}/cut", "--protocol", PROTO_NC, "--no-dem", "--mc", "0",
                                         "--no-pdf", "-o", "{d}/r1"], ERR, ["timeseries.csv"], "r1", None),
    ("report string in summary.json", ["report", "{d}/strsum", "--protocol", PROTO_NC, "--no-dem", "--mc", "0",
                                       "--no-pdf", "-o", "{d}/r2"], ERR, ["summary.json", "'big'"], "r2", None),
    ("report --dem on a NaN run", ["report", "{an}", "--protocol", PROTO_NC, "--dem", "{d}/nandem", "--mc", "0",
                                   "--no-pdf", "-o", "{d}/r3"], ERR, ["summary.json", "tau_end"], "r3", None),
    ("report into a read-only folder", ["report", "{an}", "--protocol", PROTO_NC, "--no-dem", "--mc", "0",
                                        "--no-pdf", "-o", "{ro}/r"], ERR, RO, "ro/r", None),
    ("control into a read-only folder", ["control", "-o", "{ro}/c"], ERR, RO, "ro/c", None),
    ("sweep --scheduler notanaddress", ["sweep", "--S", "1.3", "--Bi", "1", "--delta-wet", "0.22", "--M", "37",
                                        "--scheduler", "notanaddress", "-o", "{d}/w1"], ERR, ["notanaddress", "tcp://"],
     "w1", None),
    ("sweep --samples 100000000", ["sweep", "--S", "1.2:1.4", "--Bi", "1", "--delta-wet", "0.22",
                                   "--samples", "100000000", "-o", "{d}/w2"], ERR, ["--samples"], "w2", None),
    ("sweep into a read-only folder", ["sweep", "--S", "1.3", "--Bi", "1", "--delta-wet", "0.22", "--M", "37",
                                       "--workers", "1", "-o", "{ro}/w"], ERR, RO, "ro/w", None),
    ("beads --radius-range 40 inf", ["beads", str(DATA / "swelling.tif"), "--radius-range", "40", "inf",
                                     "-o", "{d}/b4"], ERR, ["--radius-range"], "b4", None),
    ("1 x 20000 frames", ["analyze", "{strip}", "--pixel-size", "7.44", "--interval", "85", "--workers", "1",
                          "-o", "{d}/o12"], ERR, ["strip.tif"], "o12", None),
    ("20000 x 2 frames", ["analyze", "{tall}", "--pixel-size", "7.44", "--interval", "85", "--workers", "1",
                          "-o", "{d}/o13"], ERR, ["tall.tif"], "o13", None),
    ("hyperstack T 4 x Z 3 x C 2 without --z", ["analyze", "{hyper}", "--pixel-size", "7.44", "--interval", "85",
                                                "-o", "{d}/o14"], ERR, ["--z"], "o14", None),
    ("truncated uncompressed TIFF", ["analyze", "{trunc}", "--pixel-size", "7.44", "--interval", "85",
                                     "-o", "{d}/o15"], ERR, ["trunc.tif"], "o15", None),
    ("3-frame uint16 stack is 3 time points", ["analyze", "{u16}", "--pixel-size", "7.44", "--interval", "85",
                                               "--workers", "1", "--overlays", "0", "-o", "{d}/o16"],
     OK, ["3 frames analysed (0 failed)"], "o16", None),
    ("wrong type", ["simulate", "--S", "abc", "--Bi", "1", "--delta-wet", "0.22", "-o", "{d}/s4"], ERR,
     ["--S", "abc"], "s4", None),
    ("predict --plot onto a .tif", ["predict", "--S", "1.4", "--Bi", "10", "--delta-wet", "0.22", "--f", "0.3",
                                    "--plot", "{plot_tif}"], ERR, ["plot.tif"], None, None),
    ("protocol monolayers .inf", ["predict", "--protocol", "{mono_inf}", "--mc", "0"], ERR, ["monolayers"], None,
     None),
    ("protocol h_um_s .inf", ["predict", "--protocol", "{h_inf}", "--mc", "0"], ERR, ["h_um_s"], None, None),
    ("protocol M 1e300", ["predict", "--protocol", "{M_huge}", "--mc", "0"], ERR, ["M"], None, None),
    ("protocol binary", ["predict", "--protocol", "{binary}"], ERR, ["binary.yaml"], None, None),
    ("protocol not UTF-8", ["predict", "--protocol", "{latin1}"], ERR, ["latin1.yaml"], None, None),
    ("protocol YAML nested 100000 deep", ["predict", "--protocol", "{deep}"], ERR, ["deep.yaml"], None, None),
    ("fit-criteria --name sweep.json", ["fit-criteria", "{d}/fc", "--boot", "0", "--name", "sweep.json"], ERR,
     ["sweep.json"], None, None),
    ("demo onto an earlier analysis", ["demo", "-o", "{d}/exp"], ERR, ["--overwrite"], None, None),
    ("report -o equal to its analysis folder", ["report", "{an}", "--protocol", PROTO_NC, "--no-dem", "--mc", "0",
                                               "--no-pdf", "-o", "{an}", "--overwrite"], ERR, ["holds the input"], None,
     None),
    ("beads into a read-only folder", ["beads", str(DATA / "swelling.tif"), "-o", "{ro}/b"], ERR, RO, "ro/b",
     None),
]


def _prepare(s):
    """Broken copies of the analysed folder and a DEM run with a NaN summary (made once)."""
    d = s["d"]
    if (d / "cut").exists():
        return
    shutil.copytree(s["an"], d / "cut")
    raw = (d / "cut" / "timeseries.csv").read_bytes()
    (d / "cut" / "timeseries.csv").write_bytes(raw[: raw.rindex(b"\n", 0, len(raw) // 2) + 20])  # cut mid-row
    shutil.copytree(s["an"], d / "strsum")
    summ = json.loads((d / "strsum" / "summary.json").read_text())
    summ["packing_radius_wet_um"] = "big"
    (d / "strsum" / "summary.json").write_text(json.dumps(summ))
    (d / "exp" / "analysis").mkdir(parents=True)
    (d / "exp" / "analysis" / "summary.json").write_text("{}")         # an earlier demo's step
    r = CliRunner().invoke(main, ["sweep", "--S", "1.3", "--Bi", "1", "--delta-wet", "0.22", "--M", "37",
                                  "--workers", "1", "-o", str(d / "fc")])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["simulate", "--S", "1.4", "--Bi", "1", "--delta-wet", "0.22", "--M", "37",
                                  "--frames", "5", "-o", str(d / "nandem")])
    assert r.exit_code == 0, r.output
    summ = json.loads((d / "nandem" / "summary.json").read_text())
    summ["tau_end"] = float("nan")                                   # as a failed run's summary
    (d / "nandem" / "summary.json").write_text(json.dumps(summ))


def _rows(table):
    for row in table:
        marks = [pytest.mark.xfail(strict=True, reason=row[-1])] if row[-1] else []
        yield pytest.param(*row[1:-1], id=row[0], marks=marks)


@pytest.mark.parametrize("args, expect, words, out", _rows(CLI))
def test_cli_case(scratch, args, expect, words, out):
    _prepare(scratch)
    if "{ro}" in " ".join(args) and not scratch["ro_works"]:
        pytest.skip("root writes into a 0o555 folder and chattr +i is not available here")
    argv = _fill(args, scratch)
    target = scratch["d"] / out if out else None
    before = _siblings(target) if target else set()
    inputs = {p: sorted(os.listdir(p)) for p in (scratch["imgs"], scratch["an"])}
    kept = {p: p.read_bytes() for p in (scratch["d"] / "fc" / "sweep.json",
                                         scratch["d"] / "exp" / "analysis" / "summary.json",
                                         Path(scratch["plot_tif"]))}
    r = CliRunner().invoke(main, argv)
    text = r.output.strip()
    if expect == ERR:
        assert r.exit_code == 2, text
        assert "Traceback" not in text and len(text.splitlines()) == 1, text
        assert text.startswith("labkit: error: "), text
        for w in words:
            assert w in text, (w, text)
        if target is not None:
            assert _siblings(target) == before, "output left behind (or a temporary sibling)"
    else:
        assert r.exit_code == 0, text
        for w in words:
            assert w in text, (w, text)
    assert {p: sorted(os.listdir(p)) for p in inputs} == inputs, "an input folder was written to"
    assert {p: p.read_bytes() for p in kept} == kept, "an earlier output or an input file was replaced"


@pytest.mark.slow
@pytest.mark.parametrize("args", [["--flatten", "inf"], ["--flatten", "1e5"], ["--radius-range", "0.001", "1e6"]],
                         ids=["beads --flatten inf", "beads --flatten 1e5", "beads --radius-range 0.001 1e6"])
def test_beads_sizes_that_cannot_finish_are_refused(scratch, args):
    # the same command without these flags takes 3.4 s here (`time labkit beads sample_data/swelling.tif -o bx`):
    # 30 s, about 9 times that, is a hang; a refusal takes well under a second of computing
    out = scratch["d"] / ("slow" + "_".join(args))
    argv = [sys.executable, "-c", "from labkit.cli import main; main()", "beads", str(DATA / "swelling.tif"),
            *args, "-o", str(out)]
    try:
        r = subprocess.run(argv, capture_output=True, text=True, timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail(f"labkit beads {' '.join(args)} ran for more than 30 s")
    err = r.stderr.strip()
    assert r.returncode == 2 and len(err.splitlines()) == 1 and err.startswith("labkit: error: "), err
    assert args[0] in err and not out.exists(), err


def test_overwrite_with_fewer_outputs_leaves_no_stale_file(scratch):
    # 4 overlays, then --overwrite with none: the folder holds exactly what a fresh run with none writes
    def files(folder):
        return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))

    a, b = scratch["d"] / "stale_a", scratch["d"] / "stale_b"
    args = ["analyze", NC, "--frames", "0:3", "--workers", "1"]
    assert CliRunner().invoke(main, [*args, "--overlays", "4", "-o", str(a)]).exit_code == 0
    assert any((a / "overlays").iterdir())
    assert CliRunner().invoke(main, [*args, "--overlays", "0", "-o", str(a), "--overwrite"]).exit_code == 0
    assert CliRunner().invoke(main, [*args, "--overlays", "0", "-o", str(b)]).exit_code == 0
    assert files(a) == files(b)


def test_overwrite_keeps_a_folder_of_the_users_own_files(scratch):
    # --overwrite replaces an output folder as a whole; a folder labkit did not write (a new user's notes, found by
    # a trial run 2026-12-23: deleted before) is refused, its file kept; an earlier labkit output is replaced
    mine = scratch["d"] / "users_folder"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    args = ["analyze", NC, "--frames", "0:3", "--workers", "1", "--overlays", "0"]
    r = CliRunner().invoke(main, [*args, "-o", str(mine), "--overwrite"])
    assert r.exit_code == 2 and "did not write (notes.txt)" in r.output, r.output
    assert (mine / "notes.txt").read_text() == "mine" and sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    ours = scratch["d"] / "labkits_folder"
    assert CliRunner().invoke(main, [*args, "-o", str(ours)]).exit_code == 0
    assert (ours / ".labkit-output").is_file()
    assert CliRunner().invoke(main, [*args, "-o", str(ours), "--overwrite"]).exit_code == 0


def test_one_inf_pixel_fails_its_frame_only(scratch):
    # one inf pixel in frame 1 of 3: frames 0 and 2 are measured, frame 1 is reported (issue 18)
    out = scratch["d"] / "inf_out"
    r = CliRunner().invoke(main, ["analyze", scratch["inf1"], "--pixel-size", "7.44", "--interval", "85",
                                  "--overlays", "0", "--workers", "1", "-o", str(out)])
    assert r.exit_code == 0, r.output
    summ = json.loads((out / "summary.json").read_text())
    # the inf pixel is in frame 1 only (_one_inf): that frame fails, the other two are measured
    assert summ["n_frames"] == 3 and list(summ["failed_frames"]) == ["1"], summ
    assert "NaN or infinite" in summ["failed_frames"]["1"], summ


def test_non_utf8_output_folder_name(scratch):
    # a folder name that is not UTF-8 (byte 0xff): cv2.imwrite crashed on it (SIGSEGV). Run as a process: the
    # terminal's stdout takes the undecodable byte back (surrogateescape), CliRunner's does not.
    out = os.fsencode(str(scratch["d"])) + b"/out-\xff"
    argv = [sys.executable, "-c", "from labkit.cli import main; main()", *ANALYZE, "-o", out]
    r = subprocess.run(argv, capture_output=True, env={**os.environ, "LC_ALL": "C.UTF-8"}, timeout=300)
    err = r.stderr.decode(errors="replace").strip()
    assert r.returncode in (0, 2), err
    if r.returncode == 0:
        assert os.path.isfile(out + b"/summary.json") and os.path.isfile(out + b"/contact_sheet.png"), err
        assert os.path.getsize(out + b"/contact_sheet.png") > 0
    else:
        assert len(err.splitlines()) == 1 and not os.path.exists(out), err
    assert not [p for p in os.listdir(os.fsencode(str(scratch["d"]))) if p.startswith(b".out-")]


def test_every_run_failing_sweep_exits_non_zero(scratch):
    # polydispersity 0.9 makes every DEM run raise (simulate allows [0, 0.5]): the sweep stores the failures
    # and exits 2, its last line the error
    out = scratch["d"] / "allfail"
    r = CliRunner().invoke(main, ["sweep", "--S", "1.3", "--Bi", "1", "--delta-wet", "0.22", "--M", "37",
                                  "--polydispersity", "0.9", "--workers", "1", "-o", str(out)])
    assert r.exit_code == 2, r.output
    assert r.output.strip().splitlines()[-1].startswith("labkit: error: every run"), r.output


def test_corrupt_parquet_part_is_one_line(scratch):
    out = scratch["d"] / "sw"
    r = CliRunner().invoke(main, ["sweep", "--S", "1.3", "--Bi", "1", "--delta-wet", "0.22", "--M", "37",
                                  "--workers", "1", "-o", str(out)])
    assert r.exit_code == 0, r.output
    parts = sorted((out / "results.parquet").glob("part-*.parquet"))
    assert parts
    parts[0].write_bytes(b"PAR1 this is not parquet PAR1")
    r = CliRunner().invoke(main, ["fit-criteria", str(out)])
    text = r.output.strip()
    assert r.exit_code == 2 and len(text.splitlines()) == 1, text
    assert parts[0].name in text, text


# -- API rows ---------------------------------------------------------------------------------------------------

def _segment(shape):
    from labkit.measure.packing import segment_packing

    return lambda: segment_packing(np.zeros(shape, np.float32))


def _grad(shape_f, shape_m, R):
    from labkit.measure.fluorescence import intensity_gradient

    return lambda: intensity_gradient(np.ones(shape_f), np.ones(shape_m, bool), 10.0, 10.0, R)


def _profile(n_bins):
    from labkit.measure.fluorescence import radial_profile

    return lambda: radial_profile(np.ones((20, 20)), np.ones((20, 20), bool), 10.0, 10.0, 8.0, n_bins=n_bins)


def _open_none():
    from labkit.io import open_stack

    return lambda: open_stack(None)


def _water(r, tau):
    from labkit.models.continuum import water_content

    return lambda: water_content(np.asarray(r), np.asarray(tau), 1.0)


def _sim(**kw):
    from labkit.workflows.dem import simulate

    return lambda: simulate(1.4, 1.0, 0.22, M=37, **kw)


def _cracks_nan():
    from labkit.measure.cracks import find_cracks

    return lambda: find_cracks(np.ones((40, 40), bool), 20.0, 20.0, float("nan"))


def _bridges_empty():
    from labkit.params import precompression_from_bridges

    return lambda: precompression_from_bridges([], bead_radius_um=67.0)


API = [
    # (id, factory, words in the error message, xfail reason)
    ("segment_packing 1 x 20000", lambda: _segment((1, 20000)), ["frame"], None),
    ("segment_packing 0 x 0", lambda: _segment((0, 0)), ["frame"], None),
    ("intensity_gradient mismatched shapes", lambda: _grad((20, 20), (21, 20), 8.0), ["mask"], None),
    ("intensity_gradient R = 0", lambda: _grad((20, 20), (20, 20), 0.0), ["R"], None),
    ("radial_profile n_bins = 0", lambda: _profile(0), ["n_bins"], None),
    ("open_stack(None)", _open_none, ["src"], None),
    ("water_content unbroadcastable", lambda: _water([0.1, 0.2, 0.3], [0.1, 0.2]), ["r", "tau"], None),
    ("simulate n_frames = 0", lambda: _sim(n_frames=0), ["n_frames"], None),
    ("simulate M = 3.5", lambda: _sim_m(3.5), ["M"], None),
    ("detect_beads 1-D", lambda: _beads(np.ones(50)), ["frame"], None),
    ("detect_beads 3-D", lambda: _beads(np.ones((4, 50, 50))), ["frame"], None),
    ("fit_swelling mismatched lengths", lambda: _fit_swelling([0, 1, 2, 3], [1.0, 1.1]), ["radius_um"], None),
    ("shrink_velocity mismatched lengths", lambda: _shrink([0, 10, 20, 30], [100.0, 99.0]), ["radius_um"], None),
    ("shrink_velocity 2-D", lambda: _shrink(np.ones((4, 2)), np.ones((4, 2))), ["time_s"], None),
    ("find_cracks R = nan", _cracks_nan, ["R"], None),
    ("precompression_from_bridges([])", _bridges_empty, ["bridge"], None),
]


def test_fit_swelling_of_no_frames_is_a_flagged_fit():
    # a result, not an error: the fit is marked not good and says why
    from labkit.measure.swelling import fit_swelling

    fit = fit_swelling(np.array([]), np.array([]))
    assert fit["good"] is False and fit["n_frames"] == 0 and "frames" in fit["reason"]


def _beads(frame):
    from labkit.measure.beads import detect_beads

    return lambda: detect_beads(frame, radius_range_px=(3, 8))


def _fit_swelling(t, r):
    from labkit.measure.swelling import fit_swelling

    return lambda: fit_swelling(np.asarray(t, float), np.asarray(r, float))


def _shrink(t, r):
    from labkit.inference.biot import shrink_velocity

    return lambda: shrink_velocity(t, r)


def _sim_m(M):
    from labkit.workflows.dem import simulate

    return lambda: simulate(1.4, 1.0, 0.22, M=M)


@pytest.mark.parametrize("factory, words",
                         [pytest.param(f, w, id=i, marks=[pytest.mark.xfail(strict=True, reason=x)] if x else [])
                          for i, f, w, x in API])
def test_api_case(factory, words):
    call = factory()
    with pytest.raises(LabkitError) as exc:
        call()
    msg = str(exc.value)
    assert "\n" not in msg, msg
    for w in words:
        assert w in msg, (w, msg)
