"""The R = 20 cm, d0 = 1.25 cm run's failure at 8.3 s (commit b24a4ba, the frame's stabilizer distance):
resumed from its 8.0 s snapshot with a snapshot every step from 8.1875 s (probe.py), the step where the PPE's
initial residual jumps and the pair that set it off, its distance in (xi, zeta) and physically."""
import h5py, numpy as np
f = h5py.File("probe.h5", "r")
d = f["diagnostics"]
t, r0 = d["t"][:], d["ppe_initial_residual"][:]
w = np.nonzero(t > 8.18)[0]
k = int(w[np.argmax(r0[w] / r0[w - 1] > 10)])
print(f"step {int(d['step'][k])} (t = {t[k]:.5f} s): PPE initial residual {r0[k-1]:.3g} -> {r0[k]:.3g}, "
      f"iterations {d['ppe_iterations'][k-1]:.0f} -> {d['ppe_iterations'][k]:.0f}, fastest {d['max_speed'][k-1]:.4f} -> {d['max_speed'][k]:.4f} cm/s")
a, b = (f["snapshots"][f"{int(d['step'][k]) - j:08d}"] for j in (2, 1))
du = np.hypot(b["u"][:] - a["u"][:], b["v"][:] - a["v"][:])
i, j = np.argsort(du)[-2:]
d0 = 1.25
for n, (x, y) in (("frame", ("xi", "zeta")), ("physical", ("x", "y"))):
    dist = np.hypot(b[x][i] - b[x][j], b[y][i] - b[y][j])
    print(f"the two most kicked particles #{i}, #{j} (du {du[i]:.2g}, {du[j]:.2g} cm/s in a step; the rest <= "
          f"{np.sort(du)[-3]:.2g}): {n} distance {dist:.4f} cm = {dist / d0:.3f} d0")
print(f"at x = {b['x'][i]:.3f}, {b['x'][j]:.3f} cm (the left wall at 0), y = {b['y'][i]:.2f}, {b['y'][j]:.2f} cm; "
      f"free-surface flags unchanged: {bool(np.all(a['free_surface'][:] == b['free_surface'][:]))}")
for fn, what in (("nods.h5", "the dynamic stabilizer off (nods.py, from 8.1875 s)"),
                 ("phys.h5", "its distance physical (phys.py, from 8.0 s)")):
    g = h5py.File(fn, "r")["diagnostics"]
    m = g["t"][:] > 8.1875
    print(f"{what}: to t = {g['t'][-1]:.3f} s the PPE initial residual stays <= {g['ppe_initial_residual'][m].max():.3g}, "
          f"the fastest particle <= {g['max_speed'][m].max():.4f} cm/s")
