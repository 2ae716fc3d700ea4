"""Every scenario of the paper (each variant) over 0.03 orbit, its arrays saved, to
compare two trees bit for bit.

Run:  PYTHONPATH=<tree>/src python benchmarks/same_results.py OUT.pkl   (in each tree)
      PYTHONPATH=<tree>/src python benchmarks/same_results.py OUT.pkl --cartesian
      PYTHONPATH=<tree>/src python benchmarks/same_results.py OUT.pkl --forces
      PYTHONPATH=<tree>/src python benchmarks/same_results.py OUT.pkl --vectors
      python benchmarks/same_results.py --compare A.pkl B.pkl

--cartesian: every bead-model variant of scenarios/*.toml and of scenarios/forces/ and
scenarios/missions/ (the added forces, damping, the Keplerian frame, the mission laws),
on run.method = "DOP853-compiled-cartesian"; the other models are left out.
--vectors: the same on run.method = "DOP853-compiled-vectors".
--forces: the variants of scenarios/forces/ and scenarios/missions/ on their own
methods (the default path with the added forces, damping, the Keplerian frame, the
mission laws).
"""
import sys, glob, pickle
import tethersim
from tethersim.scenario import load_variants
if sys.argv[1] == "--compare":
    a, b = (pickle.load(open(f, "rb")) for f in sys.argv[2:4])
    differ = [(k, v) for k in a for v in a[k]
              if k not in b or v not in b[k] or a[k][v].tobytes() != b[k][v].tobytes()]
    print(f"{len(a)} runs, {sum(len(r) for r in a.values())} arrays; differing: {differ or 'none'}")
    sys.exit(1 if differ or set(a) != set(b) else 0)
form = {"--cartesian": "DOP853-compiled-cartesian", "--vectors": "DOP853-compiled-vectors"}
method = next((form[a] for a in sys.argv[2:] if a in form), None)
cartesian = method is not None
forces = "--forces" in sys.argv[2:]
paths = [] if forces else sorted(glob.glob("scenarios/*.toml"))
changes = {"run.duration": "0.03 orbit", "run.output_interval": "10 s"}
if cartesian or forces:
    paths += sorted(glob.glob("scenarios/forces/*.toml")) + sorted(glob.glob("scenarios/missions/*.toml"))
out = {}
for path in paths:
    for label, sc in load_variants(path, changes):
        if cartesian:
            if sc.model.kind != "bead":
                continue
            run = sc.run.model_copy(update={"method": method})
            sc = sc.model_copy(update={"run": run})
        ds = tethersim.simulate(sc)
        out[(path, label)] = {k: ds[k].values.copy() for k in ds.data_vars}
        print(path, label, ds.attrs["status"], ds.attrs.get("integration_method", ""), flush=True)
pickle.dump(out, open(sys.argv[1], "wb"))
