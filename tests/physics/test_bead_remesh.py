"""The remesh retrieval method: what a split and a merge conserve, and the retrieval it
gives against the anchor method and against itself at more beads (docs/bead_model.md
section 10)."""
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.models.bead.chain import BeadChain
from tethersim.models.bead.remesh import merge, merge_index, split, split_index
from tethersim.scenario import scenario_from_dict

RHO, M = 8.35e-3, 500.0
EPS = np.finfo(float).eps


def curved_chain(n=7, seed=1):
    """A chain of unequal springs hanging 20 km down, bowed and twisted (offsets of
    tens of metres), every bead moving in its own direction (~ 1 to 10 m/s), with an
    anchor segment: nothing about it is straight or rigid."""
    rng = np.random.default_rng(seed)
    seg = 20e3 / n * (0.6 + 0.8 * rng.random(n))
    chain = BeadChain(seg, 0.3 * seg[-1], M, RHO)
    s = chain.material_coordinates()
    shape = np.sin(np.pi * s / chain.length)
    pos = np.stack([40.0 * shape + rng.normal(0, 5, n), s * (1 + 1e-3),
                    -70.0 * shape + rng.normal(0, 5, n)], axis=1)
    vel = rng.normal(0, 3.0, (n, 3)) + np.stack([np.zeros(n), np.zeros(n), 1e-3 * s], axis=1)
    return chain, pos, vel


def totals(pos, vel, mass):
    """(mass, first moment, momentum, angular momentum about O, kinetic energy)."""
    return (mass.sum(), (mass[:, None] * pos).sum(axis=0), (mass[:, None] * vel).sum(axis=0),
            (mass[:, None] * np.cross(pos, vel)).sum(axis=0),
            0.5 * np.sum(mass * np.einsum("ij,ij->i", vel, vel)))


def with_segment(chain, seg):
    return BeadChain(seg, chain.anchor, chain.subsatellite_mass, chain.tether_density)


def test_split_conserves_mass_momentum_and_angular_momentum():
    chain, pos, vel = curved_chain()
    for i in range(chain.n_beads - 1):  # every interior link in turn
        p1, v1, seg = split(pos, vel, chain, i)
        new = with_segment(chain, seg)
        m0, c0, p0, h0, k0 = totals(pos, vel, chain.masses())
        m1, c1, pm1, h1, k1 = totals(p1, v1, new.masses())
        # round-off: of sums of N terms of size m l (moments), m v, m l v
        assert m1 == pytest.approx(m0, rel=10 * EPS)
        assert np.abs(c1 - c0).max() <= 50 * EPS * m0 * 20e3
        assert np.abs(pm1 - p0).max() <= 50 * EPS * m0 * np.abs(vel).max()
        assert np.abs(h1 - h0).max() <= 50 * EPS * m0 * 20e3 * np.abs(vel).max()
        # every other bead is untouched, the new one on the chord's midpoint, and both
        # halves keep the link's length ratio to its rest length (its strain)
        assert np.array_equal(p1[:i + 1], pos[:i + 1]) and np.array_equal(p1[i + 2:], pos[i + 1:])
        # the subsatellite's and bead N's velocities (the law reads them) are kept
        assert np.array_equal(v1[0], vel[0]) and np.array_equal(v1[-1], vel[-1])
        assert np.allclose(p1[i + 1], 0.5 * (pos[i] + pos[i + 1]), rtol=0, atol=1e-12 * 20e3)
        # the kinetic energy: the closed form of section 10 (written from the two-body
        # inertia, not from the code's rotation) and its bound rho l_i |r_i'|^2 / 8
        r, dr = pos[i] - pos[i + 1], vel[i] - vel[i + 1]
        mass = chain.masses()
        mu = mass[i] * mass[i + 1] / (mass[i] + mass[i + 1])
        mc = 0.5 * RHO * chain.segment[i]
        par = (dr @ r) / (r @ r) * r
        perp = dr - par
        if 0 < i < chain.n_beads - 2:  # the three beads turn together
            gain = mu / (mu - mc / 4)
            bound = RHO * chain.segment[i] * (dr @ dr) / 8
        else:  # the subsatellite or bead N keeps its velocity; m_o: the other's new mass
            other = mass[i + 1] if i == 0 else mass[i]
            gain = 2 + mc / (other - mc / 2)
            bound = RHO * chain.segment[i] * (dr @ dr) / 4
        expected = mc / 8 * (gain * perp @ perp - par @ par)
        assert k1 - k0 == pytest.approx(expected, rel=1e-9, abs=1e-12 * k0)
        assert abs(k1 - k0) <= bound


def test_split_keeps_every_tension():
    """Strains from link lengths over rest lengths: the two halves carry the split
    link's, the others their own."""
    chain, pos, vel = curved_chain()
    i = split_index(chain.segment)
    assert i == int(np.argmax(chain.segment[:-1]))
    p1, _, seg = split(pos, vel, chain, i)
    def strains(p, c):
        links = np.linalg.norm(np.diff(np.vstack([p, [0, 0, 0]]), axis=0), axis=1)
        return links / c.rest_lengths() - 1.0
    e0, e1 = strains(pos, chain), strains(p1, with_segment(chain, seg))
    assert np.allclose(np.delete(e1, i + 1), e0, rtol=0, atol=1e-12)
    assert e1[i + 1] == pytest.approx(e0[i], abs=1e-12)


def test_merge_conserves_mass_momentum_and_angular_momentum_normal_to_the_chord():
    chain, pos, vel = curved_chain(n=9, seed=3)
    for j in range(2, chain.n_beads - 2):  # every bead merge_index may choose
        p1, v1, seg = merge(pos, vel, chain, j)
        new = with_segment(chain, seg)
        m0, c0, p0, h0, k0 = totals(pos, vel, chain.masses())
        m1, c1, pm1, h1, k1 = totals(p1, v1, new.masses())
        assert m1 == pytest.approx(m0, rel=10 * EPS)
        assert np.abs(pm1 - p0).max() <= 50 * EPS * m0 * np.abs(vel).max()
        assert np.array_equal(v1[[0, -1]], vel[[0, -1]])  # the subsatellite's, bead N's
        # along the new chord e the change is the removed bead's spin about it,
        # -m_j e.(s x V_j), s its offset from the chord; across it, none
        a, b = pos[j - 1], pos[j + 1]
        e = (a - b) / np.linalg.norm(a - b)
        s = (pos[j] - a) - e * ((pos[j] - a) @ e)
        mj = chain.masses()[j]
        dh = h1 - h0
        scale = 50 * EPS * m0 * 20e3 * np.abs(vel).max()
        assert dh @ e == pytest.approx(-mj * e @ np.cross(s, vel[j]), abs=scale)
        assert np.abs(dh - e * (dh @ e)).max() <= scale
        # the centre of mass moves by the bead's offset from where a straight chain of
        # uniform strain holds it (the chord point at l_{j-1} / (l_{j-1} + l_j) from a)
        lj1, lj = chain.segment[j - 1], chain.segment[j]
        d = pos[j] - (a + lj1 / (lj1 + lj) * (b - a))
        assert np.allclose(c1 - c0, -mj * d, rtol=0, atol=50 * EPS * m0 * 20e3)
        # kinetic energy: the lumping's loss, within the impulse's work (section 10)
        ma, mb = chain.masses()[j - 1], chain.masses()[j + 1]
        wa, wb = 0.5 * RHO * lj, 0.5 * RHO * lj1
        loss = 0.5 * (ma * wa / (ma + wa) * np.sum((vel[j - 1] - vel[j]) ** 2)
                      + mb * wb / (mb + wb) * np.sum((vel[j + 1] - vel[j]) ** 2))
        impulse = mj * np.linalg.norm(np.cross(pos[j] - (wa * a + wb * b) / mj, vel[j])) \
            / np.linalg.norm(a - b)
        rel = np.linalg.norm((ma * vel[j - 1] + wa * vel[j]) / (ma + wa)
                             - (mb * vel[j + 1] + wb * vel[j]) / (mb + wb))
        work = impulse * rel + 0.5 * impulse ** 2 * (1 / (ma + wa) + 1 / (mb + wb))
        assert -loss - work - 1e-12 * k0 <= k1 - k0 <= -loss + work + 1e-12 * k0


def test_merge_index_respects_the_longest_link():
    seg = np.array([100.0, 30.0, 40.0, 200.0, 20.0, 5.0])
    assert merge_index(seg, 70.0) == 2  # 30 + 40, not 20 + 5: link N is never merged
    assert merge_index(seg, 69.0) is None
    assert merge_index(np.array([1.0, 1.0]), 10.0) is None


# -- runs ------------------------------------------------------------------------

def fig7_like(beads, method, final_length="10 km", run_method=None, run=(), **model):
    """The Fig. 7 retrieval (Lyapunov law (1, 2, 6), Amp = (0.1, 0, 0.1) km) from 20 km."""
    data = {"model": {"kind": "bead", "beads": beads, "retrieval_method": method, **model},
            "initial": {"length": "20 km", "amplitude": ["100 m", "0 m", "100 m"]},
            "control": {"law": "lyapunov", "final_length": final_length,
                        "gains": [1.0, 2.0, 6.0], "ramp_time": "600 s"},
            "run": {"duration": "2 orbit", "rtol": 1e-8, "output_interval": "10 s",
                    "stop_at_final_length": True}}
    if run_method:
        data["run"]["method"] = run_method
    data["run"].update(run)
    return scenario_from_dict(data)


def test_remesh_run_matches_anchor_until_the_first_split_and_keeps_its_count():
    anchor = tethersim.simulate(fig7_like(10, "anchor", "12 km"))
    remesh = tethersim.simulate(fig7_like(10, "remesh", "12 km"))
    kinds = remesh["event_kind"].values
    first = float(remesh["event_time"].values[0])
    assert kinds[0] == "bead_removal" and kinds[1] == "bead_split"
    assert remesh["event_time"].values[1] == first
    assert float(anchor["event_time"].values[0]) == first
    t = remesh["time"].values
    before = t <= first
    for name in ("u_mid", "w_mid", "length", "tension0"):  # the same equations, bitwise
        assert np.array_equal(remesh[name].values[before], anchor[name].values[before])
    # shortly after (until the next removal), the split chain differs from the anchor
    # chain by less than the anchor chain differs from one of twice its beads: the
    # discretisation difference of the anchor chain there
    finer = tethersim.simulate(fig7_like(20, "anchor", "12 km"))
    second = float(remesh["event_time"].values[2])
    after = (t > first) & (t < second)
    assert after.sum() > 10
    ts = t[after]
    at = lambda ds, name: np.interp(ts, ds["time"].values, ds[name].values)  # noqa: E731
    for name in ("u_mid", "w_mid"):
        split_diff = np.abs(at(remesh, name) - at(anchor, name)).max()
        grid_diff = np.abs(at(finer, name) - at(anchor, name)).max()
        assert 0 < split_diff < grid_diff, name
    # the count never drops below the initial one, and every removal is followed by a
    # split at the same instant
    n0 = int(remesh["n_beads"].values[0])
    assert remesh["n_beads"].values.min() == n0
    assert np.sum(kinds == "bead_removal") == np.sum(kinds == "bead_split") >= 3
    assert np.all(remesh["event_n_after"].values[kinds == "bead_split"] == n0)
    # the split's momentum change is round-off; its kinetic energy change is within the
    # bound rho l |r'|^2 / 8 <= rho l_s (2 v_max)^2 / 8 of the fastest beads
    splits = kinds == "bead_split"
    assert np.all(remesh["event_delta_momentum"].values[splits] <= 1e-9)
    vmax = np.abs(remesh["bead_velocity"].values).max()
    assert np.all(np.abs(remesh["event_delta_kinetic"].values[splits])
                  <= RHO * 2e3 * (2 * np.sqrt(3) * vmax) ** 2 / 8)
    # the total mass follows the deployed length
    assert np.allclose(remesh["bead_mass"].sum("bead").values,
                       M + RHO * remesh["length"].values, rtol=1e-12)


@pytest.mark.slow  # RODAS4's Cartesian problem compiles for ~30 s
def test_remesh_on_every_compiled_path():
    """Link and Cartesian coordinates, explicit and implicit: the splits fall at the
    same instants and the tether arrives in the same state. The runs' global error is
    ~1e-6 of the signals at rtol 1e-8 (measured between the forms: 2e-4 m of 120 m,
    event times within 1e-8 of t), so the forms agree within 1e-5 of the amplitude."""
    runs = {m: tethersim.simulate(fig7_like(8, "remesh", "12 km", run_method=m))
            for m in ("DOP853-compiled", "DOP853-compiled-cartesian", "RODAS4-compiled-cartesian")}
    ref = runs["DOP853-compiled"]
    splits = ref["event_time"].values[ref["event_kind"].values == "bead_split"]
    assert splits.size >= 3
    amp = float(np.abs(ref["u_mid"]).max())
    for m, ds in runs.items():
        assert ds.attrs["status"] == "final_length", m
        got = ds["event_time"].values[ds["event_kind"].values == "bead_split"]
        assert got.size == splits.size and np.allclose(got, splits, rtol=1e-7), m
        for name in ("u_mid", "w_mid"):
            assert abs(float(ds[name][-1]) - float(ref[name][-1])) <= 1e-5 * amp, (m, name)


def deployment(method, **model):
    """2 km -> 6 km at 3 m/s (program law), springs of 600 m, slack links allowed."""
    data = {"model": {"kind": "bead", "beads": 10, "retrieval_method": method, "slack": True,
                      **model},
            "initial": {"length": "2 km", "amplitude": ["20 m", "0 m", "20 m"],
                        "length_rate": "3 m/s"},
            "control": {"law": "program", "length_rate": "3 m/s", "final_length": "6 km"},
            "run": {"duration": "0.3 orbit", "rtol": 1e-9, "output_interval": "20 s"}}
    return tethersim.simulate(scenario_from_dict(data))


def test_deployment_merges_keep_the_count_bounded_and_links_short():
    ds = deployment("remesh", min_beads=10)
    kinds = ds["event_kind"].values
    merges = kinds == "bead_merge"
    n = ds["n_beads"].values
    rest = ds["link_rest_length"].values
    assert ds.attrs["status"] == "completed" and float(ds["length"][-1]) == pytest.approx(6e3)
    # the floor from t = 0 (the 2 km chain of three 600 m springs split to ten)
    assert n[0] == 10 and n.min() == 10
    # every addition but the first is followed by a merge at the same instant
    assert merges.sum() >= np.sum(kinds == "bead_addition") - 1 >= 5
    # a bound of section 10: max(min_beads + 1, 2 l / max_link + 4), max_link = 600 m
    assert n.max() <= max(11, 2 * 6e3 / 600 + 4)
    # no spring longer than max_link_length but link N's (with its anchor)
    assert np.nanmax(rest[:, :-1][~np.isnan(rest[:, 1:])]) <= 600.0 * (1 + 1e-12)
    assert np.all(ds["event_delta_momentum"].values[merges] <= 1e-9)
    assert np.allclose(ds["bead_mass"].sum("bead").values, M + RHO * ds["length"].values,
                       rtol=1e-12)


def test_remesh_resumes_bitwise_from_a_checkpoint_after_splits(tmp_path):
    """The layout after splits (unequal springs) is what the checkpoint carries."""
    from tethersim import checkpoint as ckpt
    sc = fig7_like(8, "remesh", "12 km", run={"checkpoint_every": "300 s"})
    live, kept = tmp_path / "live" / "run.nc.checkpoint", tmp_path / "kept"
    import shutil

    def progress(t, duration):  # keep the checkpoint written after the second split
        if not kept.exists() and live.exists() and t > 4000.0:
            shutil.copytree(live.parent, kept)

    whole = tethersim.simulate(sc, progress, checkpoint=live)
    saved = ckpt.read(kept / live.name)
    resumed = tethersim.simulate(resume=kept / live.name)
    kinds = whole["event_kind"].values
    splits = whole["event_time"].values[kinds == "bead_split"]
    assert np.any(splits < saved.time) and np.any(splits > saved.time)
    for name in whole.data_vars:
        assert resumed[name].identical(whole[name]), name


@pytest.mark.parametrize("over, key", [
    ({"model.min_beads": 12}, "model.min_beads"),
    ({"model.max_link_length": "100 m"}, "model.max_link_length"),
    ({"model.retrieval_method": "remesh", "model.min_beads": 3}, "model.min_beads"),
])
def test_remesh_keys_are_refused_where_they_do_not_apply(over, key):
    with pytest.raises(tethersim.ScenarioError, match=key.replace(".", r"\.")):
        tethersim.load_scenario(Path(__file__).parents[2] / "scenarios" / "fig7_retrieval.toml",
                                overrides=over)


def amplitude_convergence(final_length, t_end, counts=(10, 20, 40, 80)):
    """The remesh chain's Fig. 7 retrieval toward final_length, run to t_end at each
    count (all before arriving: the same window in every run). D(N) = max over
    t <= t_end of |(u_mid, w_mid)| (2N beads) - (N beads). From the first three counts,
    D(N1) / D(N2) gives the observed order p (Richardson), so the next doubling should
    change the trajectory by D(N2) / 2^p; the test allows a factor 2 on it for an order
    estimated from coarse chains. The end-of-retrieval amplitude A = max(A_u, A_w), half
    peak-to-peak over the last 10 % (analysis.measures.lateral_amplitudes), is
    1-Lipschitz in that norm on a common window, so that prediction is also its
    tolerance between the two finest counts. Returns (D, p, tolerance, A)."""
    from tethersim.analysis.measures import lateral_amplitudes
    grid = np.arange(0.0, t_end + 1.0, 10.0)
    runs, amp = {}, {}
    for n in counts:
        ds = tethersim.simulate(fig7_like(n, "remesh", final_length,
                                          run={"duration": f"{t_end} s"}))
        assert ds.attrs["status"] == "completed", (n, ds.attrs["status"])
        assert np.sum(ds["event_kind"].values == "bead_split") >= 1, n  # remeshed
        runs[n] = np.stack([np.interp(grid, ds["time"].values, ds[k].values)
                            for k in ("u_mid", "w_mid")])
        amp[n] = max(lateral_amplitudes(ds))
    diff = {n: np.abs(runs[m] - runs[n]).max() for n, m in zip(counts, counts[1:])}
    n1, n2 = counts[:2]
    order = np.log2(diff[n1] / diff[n2])
    tolerance = 2.0 * diff[n2] / 2.0 ** order
    return diff, order, tolerance, amp


def test_remesh_end_of_retrieval_amplitude_converges():
    """20 km toward 15 km under the Fig. 7 law, 3000 s (to ~18 km, 1 to 8 splits per
    run): the trajectory's observed order from 10-20-40 beads is the chain's O(h^2)
    (sections 6, 7; measured 2.6), 40 -> 80 beads changes the trajectory as that order
    predicts, and the end amplitude by less than the tolerance it gives (measured:
    D = 98, 15.8, 2.5 m, p = 2.63; tolerance 5.1 m; A = 98.2, 102.5, 101.87, 101.82 m)."""
    diff, order, tolerance, amp = amplitude_convergence("15 km", 3000.0)
    assert 1.5 <= order <= 3.5, (diff, order)
    assert diff[40] <= tolerance, (diff, order)
    assert abs(amp[80] - amp[40]) <= tolerance, (amp, tolerance)


@pytest.mark.slow  # ~1 min: four retrievals to 5700 s, the finest of 80 beads
def test_remesh_end_of_retrieval_amplitude_converges_to_10_km():
    """The same toward 10 km, to 5700 s (before the first of these runs arrives: 5769 s
    at 80 beads)."""
    diff, order, tolerance, amp = amplitude_convergence("10 km", 5700.0)
    assert 1.0 <= order <= 4.0, (diff, order)
    assert diff[40] <= tolerance, (diff, order)
    assert abs(amp[80] - amp[40]) <= tolerance, (amp, tolerance)
