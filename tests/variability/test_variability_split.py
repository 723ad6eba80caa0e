"""The random damage split: totals per contact conserved exactly, reproducible, independent of
the row order, Beta-distributed shares; and through the recorder hook on a real collision."""

import numpy as np
import pytest

from producedem.core.errors import ParameterError
from producedem.variability import ledger_split, split_rows


def ledger(n_pairs=300, seed=0):
    """Synthetic ledger rows: ``n_pairs`` body contacts (two rows each, equal halves), one wall
    row per fruit and one body contact whose other body is not a fruit (one row)."""
    r = np.random.default_rng(seed)
    fruit, contact, kind, bv, ba, bd = [], [], [], [], [], []
    for c in range(n_pairs):
        a, b = r.choice(20, 2, replace=False)
        half = r.uniform(1.0, 500.0, 3)
        for f in (a, b):
            fruit.append(f)
            contact.append(1000 + 7 * c)
            kind.append(1)
            bv.append(half[0])
            ba.append(half[1])
            bd.append(half[2] / 100)
    for f in range(20):
        fruit.append(f)
        contact.append(5 + f)
        kind.append(0)
        bv.append(10.0 + f)
        ba.append(20.0 + f)
        bd.append(1.0)
    fruit.append(3)
    contact.append(999_999)
    kind.append(1)
    bv.append(42.0)
    ba.append(43.0)
    bd.append(0.5)
    n = len(fruit)
    return {"fruit": np.array(fruit), "contact": np.array(contact), "kind": np.array(kind),
            "bv": np.array(bv), "ba": np.array(ba), "bd": np.array(bd),
            "set": np.array(["x"] * n, dtype=object), "peak_force": np.ones(n)}


def per_contact(rows, col):
    out = {}
    for c, v in zip(rows["contact"], rows[col], strict=True):
        out[c] = out.get(c, 0.0) + v
    return out


def test_random_split_conserves_each_contact_total_and_the_overall_total():
    rows = ledger()
    out = split_rows(rows, "random", beta=2.0, seed=11)
    for col in ("bv", "ba", "bd"):
        before, after = per_contact(rows, col), per_contact(out, col)
        for c in before:
            assert after[c] == pytest.approx(before[c], rel=1e-14, abs=0)
        assert out[col].sum() == pytest.approx(rows[col].sum(), rel=1e-13)
        assert not np.allclose(out[col], rows[col])
    wall = rows["kind"] == 0
    lone = rows["contact"] == 999_999
    for col in ("bv", "ba", "bd"):
        assert np.array_equal(out[col][wall | lone], rows[col][wall | lone])
    assert np.all(out["ba"] >= 0)
    assert split_rows(rows, "equal")["bv"] is not rows["bv"]
    assert np.array_equal(split_rows(rows, "equal")["bv"], rows["bv"])


def test_random_split_is_reproducible_and_independent_of_row_order():
    rows = ledger()
    a = split_rows(rows, "random", 2.0, seed=3)
    b = split_rows(rows, "random", 2.0, seed=3)
    c = split_rows(rows, "random", 2.0, seed=4)
    assert np.array_equal(a["bv"], b["bv"])
    assert not np.array_equal(a["bv"], c["bv"])
    perm = np.random.default_rng(9).permutation(len(rows["fruit"]))
    shuffled = {k: v[perm] for k, v in rows.items()}
    s = split_rows(shuffled, "random", 2.0, seed=3)
    key = {(c, f): v for c, f, v in zip(a["contact"], a["fruit"], a["bv"], strict=True)}
    for c, f, v in zip(s["contact"], s["fruit"], s["bv"], strict=True):
        assert v == key[(c, f)]


@pytest.mark.parametrize("beta", [1.0, 2.0, 8.0])
def test_shares_follow_the_symmetric_beta(beta):
    rows = ledger(n_pairs=4000, seed=1)
    out = split_rows(rows, "random", beta, seed=0)
    body = (rows["kind"] == 1) & (rows["contact"] != 999_999)
    # share of the lower-index fruit of each contact
    shares = []
    idx = np.nonzero(body)[0]
    for i, j in zip(idx[0::2], idx[1::2], strict=True):
        lo = i if rows["fruit"][i] < rows["fruit"][j] else j
        shares.append(out["bv"][lo] / (rows["bv"][i] + rows["bv"][j]))
    shares = np.array(shares)
    var = 1.0 / (4.0 * (2.0 * beta + 1.0))  # Beta(a, a): mean 1/2, variance 1/(4 (2a + 1))
    assert shares.mean() == pytest.approx(0.5, abs=5 * np.sqrt(var / len(shares)))
    assert shares.var() == pytest.approx(var, rel=0.08)
    # the same share for BV, BA and BD of a contact
    ba_share = out["ba"][idx[0]] / (rows["ba"][idx[0]] + rows["ba"][idx[1]])
    bv_share = out["bv"][idx[0]] / (rows["bv"][idx[0]] + rows["bv"][idx[1]])
    assert ba_share == pytest.approx(bv_share, rel=1e-12)


def test_bad_split_settings_are_refused():
    with pytest.raises(ParameterError, match="damage_split"):
        split_rows(ledger(3), "half")
    with pytest.raises(ParameterError, match="split_beta"):
        split_rows(ledger(3), "random", beta=0.0)
    assert ledger_split("equal", 2.0, 0) is None


def collide(tmp_path, split, parameters="mean"):
    """Two apple spheres meeting at 3 m/s (no gravity): one bruising apple-apple contact,
    set up through ``configure_variability`` as a scenario would."""
    from producedem.core.simulation import Simulation
    from producedem.registry import get_registry
    from producedem.results.recorder import Fruit, RunRecorder
    from producedem.scenarios.scene import produce_material, produce_templates
    from producedem.variability import configure_variability

    reg = get_registry()
    produce = reg.get("produce", "apple")
    sim = Simulation(gravity=(0, 0, 0), max_impact_speed=3.0)
    # walls=(None,): the kernel of the pairs tests (there is no wall in this scene)
    var = configure_variability(sim, produce, {"seed": 1, "parameters": parameters,
                                               "damage_split": split, "split_beta": 2.0}, 2)
    t = produce_templates(produce, [0.07, 0.07], "sphere", seed=0)
    fruits = []
    for k, (x, v) in enumerate(((-0.036, 1.5), (0.036, -1.5))):
        body = sim.add_clump((x, 0, 0), t[k].pebbles, t[k].mass, t[k].inertia, t[k].r_eq,
                             material=produce_material(produce), velocity=(v, 0, 0))
        fruits.append(Fruit(body, "apple", t[k].diameter, t[k].mass, t[k].mesh))
    var.apply(sim, fruits)
    rec = RunRecorder(tmp_path / f"{split}-{parameters}.nc", fruits, **var.recorder_kwargs())
    rec.start(sim)
    sim.run(duration=0.02, callback=rec, callback_every=200)
    return rec.finish(sim, reg.get("overlap", "none"))


@pytest.mark.parametrize("parameters", ["mean", "drawn"])
def test_recorder_hook_splits_a_real_collision_and_keeps_the_total(tmp_path, parameters):
    equal = collide(tmp_path, "equal", parameters)
    rand = collide(tmp_path, "random", parameters)
    assert len(equal["bruise_bv"]) == 2 and equal["bruise_kind"].values.tolist() == [1, 1]
    assert equal["bruise_bv"].values[0] == pytest.approx(equal["bruise_bv"].values[1])
    for col in ("bruise_bv", "bruise_ba", "bruise_bd"):
        assert rand[col].values.sum() == pytest.approx(equal[col].values.sum(), rel=1e-12)
        assert not np.allclose(rand[col].values, equal[col].values)
    assert rand["bv"].values.sum() == pytest.approx(equal["bv"].values.sum(), rel=1e-12)
    assert ("drawn_produce_E_star" in equal) == (parameters == "drawn")
