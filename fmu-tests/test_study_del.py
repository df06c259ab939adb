"""``towerwse study``'s damage-equivalent loads, recomputed with fatpack (issue 22).

A small study (one 12 m/s case, ROSCO with its EKF and the built-in controller) writes
its per-run OpenFAST ``.out`` series and ``metrics.csv``; the DELs of ``TwrBsMyt``
(m = 4) and ``RootMyc1`` (m = 10) over the same 600 s window (after
``--skip-start``) are computed here with fatpack's rainflow count at a 1 Hz equivalent,
``DEL = (Σ n_i S_i^m / n_eq)^(1/m)``, ``n_eq`` = the window's length in seconds, and must
agree with towerwse's within 1 % (towerwse, like ASTM E1049, counts the residue as half
cycles, ``n_i`` = ½). fatpack's ``find_rainflow_ranges`` (what pCrunch sums) counts the
residue's second pass as full cycles: that DEL may only be higher (measured: by up to
1.0 % at m = 4 and 2.9 % at m = 10; the test allows 5 %).
"""

from __future__ import annotations

import csv
import subprocess
from pathlib import Path

import fatpack
import numpy as np
import pytest

import helpers

ROSCO_INPUT = helpers.ROOT.parent / "shared" / "reference" / "rosco" / "DISCON_NREL5MW.IN"
SKIP_S = 60.0


def rosco_library() -> Path | None:
    try:
        import rosco
    except ImportError:
        return None
    lib = Path(rosco.__file__).parent / "lib" / "libdiscon.so"
    return lib if lib.is_file() else None


def read_out(path: Path) -> dict[str, np.ndarray]:
    """An OpenFAST text output: channel name -> values."""
    lines = path.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if line.split()[:1] == ["Time"])
    names = lines[head].split()
    rows = [list(map(float, line.split())) for line in lines[head + 2:] if line.strip()]
    data = np.array(rows)
    return {n: data[:, i] for i, n in enumerate(names)}


def fatpack_del(x: np.ndarray, m: float, seconds: float) -> tuple[float, float]:
    """The 1 Hz DEL of ``x`` with fatpack's rainflow count: (residue as half cycles, as
    ASTM E1049 and towerwse count it; residue as fatpack's ``find_rainflow_ranges``
    and pCrunch count it, full cycles of the residue's second pass)."""
    reversals, _ = fatpack.find_reversals(x, k=4096)
    cycles, residue = fatpack.find_rainflow_cycles(reversals)
    full = np.abs(cycles[:, 1] - cycles[:, 0])
    half = np.abs(np.diff(residue))
    astm = (np.sum(full**m) + 0.5 * np.sum(half**m)) / seconds
    ranges = fatpack.find_rainflow_ranges(x, k=4096)
    return float(astm ** (1.0 / m)), float((np.sum(ranges**m) / seconds) ** (1.0 / m))


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    lib = rosco_library()
    if lib is None or not ROSCO_INPUT.is_file():
        pytest.skip("ROSCO's libdiscon.so (requirements-rosco.txt) or the shared DISCON input is missing")
    out = tmp_path_factory.mktemp("study")
    exe = helpers.ROOT / "target" / "release" / "towerwse"
    subprocess.run(
        [str(exe), "study", "--controller", str(lib), "--controller-input", str(ROSCO_INPUT),
         "--wind-speeds", "12", "--seeds", "1", "--duration", "660",
         "--skip-start", str(SKIP_S), "--variants", "rosco-ekf,builtin", "--jobs", "1",
         "--out-dir", str(out)],
        cwd=helpers.ROOT, check=True, capture_output=True,
    )
    return out


def test_dels_match_fatpack_within_one_percent(study):
    with open(study / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2, rows
    checked = 0
    for row in rows:
        series = read_out(study / "series" / f"{row['case']}_{row['variant']}.out")
        keep = series["Time"] >= SKIP_S
        seconds = series["Time"][keep][-1] - series["Time"][keep][0]
        for channel, m, column in (("TwrBsMyt", 4.0, "tower_base_del_m4"), ("RootMyc1", 10.0, "blade_root_del_m10")):
            ours = float(next(v for k, v in row.items() if k.startswith(column)))
            astm, pcrunch = fatpack_del(series[channel][keep], m, seconds)
            print(f"{row['variant']} {channel} m={m:g}: towerwse {ours:.1f}, fatpack "
                  f"(residue as half cycles) {astm:.1f}, fatpack find_rainflow_ranges {pcrunch:.1f} kN m")
            assert ours > 0.0
            assert ours == pytest.approx(astm, rel=0.01), (row["variant"], channel, ours, astm)
            # Counting the residue as full cycles can only add damage: measured +0.2 to
            # +1.0 % at m = 4 and +1.1 to +2.9 % at m = 10 over these 600 s windows.
            assert astm <= pcrunch <= 1.05 * astm, (row["variant"], channel, astm, pcrunch)
            checked += 1
    assert checked == 4
