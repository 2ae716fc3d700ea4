"""The report's section on a retrieval figure (Figs. 7, 8, 10): divergence, agreement with
the bead model, longitudinal bobbing, attenuation of the lateral motion, skip-rope."""
from __future__ import annotations

import math

from .numbers import amplitude, bobbing, fmt, max_difference, spectral_amplitude, status_line, window
from .sections import runs_table, skip_rope_lines


# the verdict over many runs (scripts/findings_maps.py writes docs/findings.md)
FINDINGS_ATTENUATION = (
    " This run decides the rule, not the claim: the maps of [findings.md](findings.md) "
    "(section 3) do, made with the remesh bead chain, which keeps its 40 beads to the end "
    "of the retrieval (checked on the key cases against 20 and 80, section 1) where the "
    "anchor chain keeps 4 of its 80 at 1 km. With the resolved chain as with the anchor "
    "chain, over retrieval speed and final length the bead chain's amplitude at arrival over "
    "its start stays above 1 in orbit, and over the initial amplitude it falls clearly below "
    "1 only where a large in-plane motion dominates (not reproduced in orbit); it stays below "
    "1 in the simplified system. The nonlinear Galerkin (3, 3) model attenuates in orbit: in "
    "orbit the finding depends on the model, not on the bead chain's resolution.")


def retrieval_section(title, claim, image, runs, bead_label="Bead") -> list[str]:
    lines = [f"## {title}", "", f"**Paper:** {claim}", "", f"![{title}](../figures/{image})", ""]
    lines += runs_table(runs) + [""]
    diverged = {k: float(ds.attrs["divergence_orbits"]) for k, ds in runs.items()
                if ds.attrs.get("status") == "diverged"}
    galerkin = [k for k in runs if "Galerkin" in k]
    nl = [k for k in galerkin if k.startswith("Nonlinear")]
    if nl:
        hit = [k for k in nl if k in diverged]
        if hit:
            lines.append("**Divergence: reproduced**: " + ", ".join(
                f"{k} at {fmt(diverged[k], 3)} orbit" for k in hit) + ".")
        else:
            lines.append("**Divergence: not reproduced**: no nonlinear Galerkin run diverged ("
                         + ", ".join(f"{k}: {status_line(runs[k])}" for k in nl) + "); see Fig. 9.")
        lines.append("")
    b = runs.get(bead_label)
    if b is not None and len(runs) > 1:
        rows, rel = [], {}
        for k, ds in runs.items():
            if k == bead_label:
                continue
            cells = []
            for name in ("u_mid", "w_mid", "theta", "v_end"):
                d, r = max_difference(window(b, 0.0, 0.3), window(ds, 0.0, 0.3), name)
                rel[(k, name)] = d / r if r > 1e-9 else math.nan  # nan: the motion is absent
                cells.append(fmt(rel[(k, name)], 2))
            rows.append(f"| {k} | " + " | ".join(cells) + " |")
        lines += ["Agreement with the bead model up to 0.3 orbit (largest difference over the "
                  "bead model's range there):", "",
                  "| model | u(l/2) | w(l/2) | theta | v(l) |", "|---|---|---|---|---|"] + rows + [""]
        lateral_ok = all(not (v > 0.1) for (k, n), v in rel.items() if n != "v_end")
        lin_v = [v for (k, n), v in rel.items() if n == "v_end" and k.startswith("Linear")]
        nl_v = [v for (k, n), v in rel.items() if n == "v_end" and not k.startswith("Linear")]
        ok = lateral_ok and all(v > 0.3 for v in lin_v) and all(v < 0.2 for v in nl_v)
        lines += [f"**Agreement up to 0.3 orbit: {'reproduced' if ok else 'partly'}** (rule: "
                  "lateral motion and libration within 10 % for every model; v(l) within 20 % "
                  "for the nonlinear model and off by more than 30 % for the linear one).", ""]
    if b is not None:
        end = float(b["orbits"][-1])
        # bobbing early in the retrieval (the paper: up to ~0.3 orbit) per model
        rows, bob = [], {}
        for k, ds in runs.items():
            f_lat, f_v, ratio = bobbing(ds, 0.05, min(0.35, float(ds["orbits"][-1])))
            two = spectral_amplitude(ds, "v_end", 2 * f_lat, 0.05, 0.35) if math.isfinite(f_lat) else math.nan
            bob[k] = (ratio, two)
            rows.append(f"| {k} | {fmt(1e3 * f_lat, 4)} | {fmt(1e3 * f_v, 4)} | {fmt(ratio, 3)} | {fmt(two, 3)} |")
        lines += ["Longitudinal bobbing, 0.05-0.35 orbit (dominant frequencies of the lateral "
                  "motion and of v(l), and the amplitude of v(l) at twice the lateral frequency):", "",
                  "| model | f lateral [mHz] | f v(l) [mHz] | ratio | v(l) at 2 f_lat [m] |",
                  "|---|---|---|---|---|"] + rows + [""]
        nonlin = [k for k in bob if not k.startswith("Linear")]
        lin = [k for k in bob if k.startswith("Linear")]
        ok = all(abs(bob[k][0] - 2) < 0.2 for k in nonlin) and all(
            bob[k][1] < 0.1 * bob[bead_label][1] for k in lin)
        lines += [f"**Bobbing: {'reproduced' if ok else 'not reproduced'}** (rule: ratio within "
                  "10 % of 2 for the bead and nonlinear models, and the linear model's v(l) "
                  "component at twice the lateral frequency below a tenth of the bead model's).", ""]
        # lateral amplitude early and late
        rows, att = [], {}
        for k, ds in runs.items():
            e = float(ds["orbits"][-1])
            a0 = max(amplitude(ds, "u_mid", 0.0, 0.2), amplitude(ds, "w_mid", 0.0, 0.2))
            a1 = max(amplitude(ds, "u_mid", e - 0.15, e), amplitude(ds, "w_mid", e - 0.15, e))
            att[k] = a1 / a0
            rows.append(f"| {k} | {fmt(a0)} | {fmt(a1)} | {fmt(a1 / a0, 3)} | {fmt(float(ds.length[-1]) / 1e3, 3)} |")
        lines += ["Lateral amplitude (half range of u(l/2), w(l/2), the larger) in the first 0.2 "
                  "orbit and the last 0.15 orbit of each run:", "",
                  "| model | early [m] | late [m] | late / early | length at the end [km] |",
                  "|---|---|---|---|---|"] + rows + [""]
        lin_att = [att[k] for k in att if k.startswith("Linear")]
        verdict = "reproduced" if att[bead_label] < 1 and all(a > 1 for a in lin_att) else (
            "partly" if lin_att and att[bead_label] < min(lin_att) else "not reproduced")
        lines += [f"**Attenuation: {verdict}** (rule: the bead model's late/early amplitude below 1 "
                  "and the linear model's above 1; 'partly' when the bead model's only grows less). "
                  "For reference, the adiabatic invariant of a string whose tension scales with its "
                  "length predicts amplitude ~ l^(-1/4), a growth of "
                  f"{fmt((float(b.length[0]) / float(b.length[-1])) ** 0.25, 3)} over this retrieval."
                  + (FINDINGS_ATTENUATION if b.attrs.get("system_kind") == "orbiting" else ""), ""]
        if b.attrs.get("system_kind") == "orbiting":  # planar systems cannot skip-rope
            lines += skip_rope_lines(b, end)
    return lines
