"""The suite benchmark's bookkeeping: ratios to each field's own bar, the summary lines, the
spread of ``--limit``, the oracle row against the true maxima, and files that appear whole."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from fieldscout.bench.suite import _pick, _ratios, recon_suite, suite_fields
from fieldscout.bench.suite_report import suite_markdown, suite_summary, write_suite
from fieldscout.errors import ConfigurationError


def _table():
    rows = []
    for f, gp_path, gp_stop in (("a", 8.0, "complete"), ("b", math.inf, "budget")):
        for m, path, found, stop, mult in (("lawnmower-rbf", 10.0, 2, "complete", 1.0),
                                           ("gp-adaptive", gp_path, 2 if math.isfinite(gp_path) else 1, gp_stop, 1.2),
                                           ("oracle", 4.0, 2, "", math.nan)):  # fmt: skip
            rows.append({"field": f, "method": m, "found": found, "significant": 2, "claims": 4,
                         "false": int(m == "gp-adaptive"), "path": path, "path_total": 12.0, "stop": stop,
                         "self_stop": stop == "complete" if stop else math.nan, "stop_multiple": mult,
                         "note": ""})  # fmt: skip
    return _ratios(pd.DataFrame(rows))


def test_ratios_are_to_the_same_fields_bars():
    df = _table().set_index(["field", "method"])
    assert df.loc[("a", "gp-adaptive"), "ratio_lawnmower"] == pytest.approx(0.8)
    assert df.loc[("a", "oracle"), "ratio_gp"] == pytest.approx(0.5)
    assert df.loc[("b", "oracle"), "ratio_lawnmower"] == pytest.approx(0.4)
    assert np.isnan(df.loc[("b", "oracle"), "ratio_gp"])  # the GP found not all of b's maxima: no bar
    assert np.isinf(df.loc[("b", "gp-adaptive"), "ratio_lawnmower"])


def test_summary_counts_over_the_suite():
    s = {r["method"]: r for r in suite_summary(_table())}
    gp = s["gp-adaptive"]
    assert gp["recall"] == pytest.approx(3 / 4) and gp["false_claim_rate"] == pytest.approx(2 / 8)
    assert gp["self_stop_rate"] == pytest.approx(0.5) and gp["worst_field"] == "b"
    assert gp["all_found_fields"] == 1
    assert s["oracle"]["median_ratio_lawnmower"] == pytest.approx(0.4) and math.isnan(s["oracle"]["self_stop_rate"])


def test_limit_spreads_over_the_suite():
    names = suite_fields("random")
    assert len(names) == 40
    picked = _pick(names, None, 4)
    kinds = {n.split("-")[1] for n in picked}
    assert len(picked) == 4 and kinds == {"mixture", "gp"}  # both halves of the suite, not its first four
    with pytest.raises(ConfigurationError, match="hills"):
        _pick(suite_fields("catalogue"), ["hils"], None)


def test_oracle_row_tours_the_true_maxima(tmp_path):
    df = recon_suite("catalogue", fields=["twin-peaks"], methods=["oracle"], workers=1)
    r = df.iloc[0]
    assert r["significant"] == 2 and r["found"] == 2 and r["path"] > 0
    assert df.attrs["fields"] == ["twin-peaks"]
    write_suite(df, tmp_path / "t")
    text = (tmp_path / "t.md").read_text()
    assert "twin-peaks" in text and "start seed 0" in text and suite_markdown(df) in text
    assert not list(tmp_path.glob("*.part"))
