# %% [markdown]
# # boxfish from Python: the forward gait, a frequency sweep, the speed line
#
# A notebook-style script (cells marked `# %%`, as Jupyter, VS Code and
# jupytext read them). It runs the paper's forward gait, plots the speed and
# the yaw, sweeps the tail-beat frequency and fits the speed line, which
# reproduces a number of `docs/paper-comparison.md` (section 3): at
# K_T = 20 deg the steady speed is v = 0.0691 f m/s per Hz, r^2 = 1.00000,
# with a zero intercept.
#
#     pip install ./runtime/python matplotlib
#     python docs/python_example.py [--out DIR]
#
# The figures go to DIR (default `target/python-example`). About 10 s on two
# cores: six 300 s runs for the sweep.

# %%
import argparse
import os
import sys

import matplotlib.pyplot as plt
import numpy as np

import boxfish

here = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--out", default=os.path.join(here, "..", "target", "python-example"))
out = parser.parse_args().out
os.makedirs(out, exist_ok=True)

# %% [markdown]
# ## 1. The forward gait (Fig. 4): f = 1 Hz, K_T = 20 deg, 20 s
#
# `simulate` returns the CSV's columns as numpy arrays (SI, radians) and the
# summary that `boxfish simulate forward --summary -` prints.

# %%
samples, summary = boxfish.simulate("forward")
t = samples["t"]
m = summary["metrics"]
print(f"forward gait: {summary['samples']} samples, {m['displacement']:.3f} m in {summary['t_final']:.0f} s, "
      f"mean v_x {m['mean_forward_speed']:.4f} m/s over the last {m['window_s']:.0f} s")

fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
ax1.plot(t, samples["v_x"], label="v_x (body frame)")
ax1.plot(t, np.hypot(samples["Xd"], samples["Yd"]), label="horizontal speed", alpha=0.7)
ax1.set_ylabel("speed, m/s")
ax1.legend()
ax2.plot(t, np.degrees(samples["psi"]))
ax2.set_ylabel("yaw psi, deg")
ax2.set_xlabel("t, s")
fig.suptitle("boxfish forward gait (1 Hz, K_T = 20 deg)")
fig.tight_layout()
fig.savefig(os.path.join(out, "forward_speed_yaw.png"), dpi=100)

# %% [markdown]
# ## 2. Sweep the frequency (Fig. 6)
#
# The same runs as `boxfish sweep forward --grid f=0.5:3:0.5 --grid K_T=20`
# (300 s each, the default for a built-in scenario, so that the speed has
# settled); one dict per run, in grid order.

# %%
def progress(done, total):
    if sys.stdout.isatty():
        print(f"  run {done}/{total}", end="\r" if done < total else "\n", flush=True)


rows = boxfish.sweep("forward", grid={"f": "0.5:3:0.5", "K_T": [20]}, progress=progress)
f = np.array([r["f"] for r in rows])
v = np.array([r["mean_speed_m_s"] for r in rows])
assert all(r["status"] == "ok" and r["steady_from_s"] is not None for r in rows)
for r in rows:
    print(f"  f = {r['f']:.1f} Hz: {r['mean_speed_m_s']:.4f} m/s ({r['mean_speed_bl_s']:.3f} BL/s), "
          f"settled from {r['steady_from_s']:.0f} s")

# %% [markdown]
# ## 3. Fit the speed line
#
# A straight line v = a f + b by least squares, and its r^2.

# %%
(a, b), residuals, *_ = np.linalg.lstsq(np.column_stack([f, np.ones_like(f)]), v, rcond=None)
r2 = 1 - np.sum((v - (a * f + b)) ** 2) / np.sum((v - v.mean()) ** 2)
print(f"speed line at K_T = 20 deg: v = {a:.4f} f m/s per Hz, intercept {b:+.1e} m/s, r^2 = {r2:.5f}")
print(f"(docs/paper-comparison.md: v = 0.0691 f m/s per Hz, r^2 = 1.00000, zero intercept)")

fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(f, v, "o", label="simulated (300 s runs)")
grid = np.linspace(0, f.max(), 50)
ax.plot(grid, a * grid + b, "-", label=f"v = {a:.4f} f {b:+.1e}, r$^2$ = {r2:.5f}")
ax.set_xlabel("tail-beat frequency f, Hz")
ax.set_ylabel("mean speed, m/s")
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(out, "speed_line.png"), dpi=100)
print(f"figures in {os.path.normpath(out)}")
