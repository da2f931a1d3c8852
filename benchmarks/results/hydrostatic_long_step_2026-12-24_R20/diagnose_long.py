"""The R = 20 cm, d0 = 0.5 cm LONG_STEP failure (probe20.py's snapshot-per-step file from 2.47 s): the first
particle to run away, its growth, and its neighbours' (the numbers quoted in benchmarks/README.md)."""
import h5py, numpy as np
f = h5py.File("probe20.h5", "r")
S, d = f["snapshots"], f["diagnostics"]
fast = {}
for k in range(470, 501):
    a = S[f"{k:08d}"]
    sp = np.where(a["kind"][:] == 0, np.hypot(a["u"][:], a["v"][:]), 0.0)
    fast[k] = (int(np.argmax(sp)), float(sp.max()))
i = fast[500][0]
print(f"the fastest particle at step 500 (t = {S['00000500'].attrs['t']:.4f} s): #{i}, {fast[500][1]:.2f} cm/s")
for k in (470, 480, 485, 490, 495, 499, 500):
    a = S[f"{k:08d}"]
    print(f"  step {k} t = {a.attrs['t']:.4f} s: #{i} (u, v) = ({a['u'][i]:.4f}, {a['v'][i]:.4f}) cm/s at (x, y) = "
          f"({a['x'][i]:.3f}, {a['y'][i]:.3f}) cm, flagged {bool(a['free_surface'][i])}; fastest #{fast[k][0]} {fast[k][1]:.4f}")
a, b = S["00000490"], S["00000499"]
sp_a, sp_b = np.hypot(a["u"][i], a["v"][i]), np.hypot(b["u"][i], b["v"][i])
dt = b.attrs["t"] - a.attrs["t"]
print(f"growth 490 -> 499: x{sp_b / sp_a:.1f} in {dt:.4f} s, rate {np.log(sp_b / sp_a) / dt:.0f} /s; "
      f"displacement {np.hypot(b['x'][i] - a['x'][i], b['y'][i] - a['y'][i]):.4f} cm")
m = d["step"][:] > 400
print(f"max speed from 2.47 s: {d['max_speed'][m].max():.2f} cm/s; reached t = {d['t'][-1]:.3f} s (chunk 1: no wall crossed)")
