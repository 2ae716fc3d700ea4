"""Bad control input is refused before anything runs: exit 2, one line naming the key."""
import subprocess
import sys
from pathlib import Path

import pytest

FIG7 = Path(__file__).resolve().parents[2] / "scenarios" / "fig7_retrieval.toml"

CASES = [
    (['control.final_length="-1 km"'], "control.final_length", "greater than 0"),
    (['control.final_length="25 km"'], "control.final_length", "below initial.length"),
    (["control.gains=[nan, 2.0, 6.0]"], "control.gains", "finite"),
    (["control.gains=[1.0, inf, 6.0]"], "control.gains", "finite"),
    (["control.gains=[1.0, 2.0]"], "control.gains", "takes 3 gains"),
    (['control.law="warp"'], "control.law", ""),
    (['control.ramp_time="-5 s"'], "control.ramp_time", "greater than or equal to 0"),
    (['control.law="program"', 'control.final_length="1 km"'], "control", "length_rate"),
]


@pytest.mark.parametrize("sets,key,words", CASES, ids=[c[1] + ":" + c[0][0] for c in CASES])
def test_bad_control_input(tmp_path, sets, key, words):
    out = tmp_path / "o.nc"
    args = [a for s in sets for a in ("--set", s)]
    res = subprocess.run([sys.executable, "-m", "tethersim", "run", str(FIG7), "-o", str(out),
                          "-q", *args], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr
    assert key in lines[0] and words in lines[0], lines[0]
    assert not out.exists()
