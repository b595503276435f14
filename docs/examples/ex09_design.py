"""A dome of -30 1/m by design: the Ritz plate inverted first, then Gauss-Newton on 3D solves.

``comparison.design`` takes the appendix-B square with the modulus ratio ``alpha`` free in
[0.5, 0.95] and a target dome of -30 1/m (both principal curvatures, 2 %, error bar included). The
reduced stage inverts the uniform-curvature (Ritz) plate of the swollen bilayer: its alpha gives a
3D dome 14 % shallower than asked, since the Ritz plate overestimates the curvature. The 3D stage
then takes Gauss-Newton steps with the derivative of the curvature from the adjoint of the
equilibrium (one factorisation of the tangent, no extra solve per variable) until the 3D value, with
its bar, is within the tolerance (docs/design.md).

The figure shows the Ritz curvature against alpha (the reduced model the design starts from), each 3D
solve of the correction with its error bar, the adjoint tangent at the last one, and the target with
its tolerance band: the design is where the 3D points, not the reduced curve, meet the band.

The margin search (a bifurcation of the design) is left out here (``margin=False``) so that the
example runs in about 15 s; ``gelsheets design appendix_b --kappa-1 -30 --kappa-2 -30 --free
alpha=0.5:0.95`` does it too.

Run as ``python docs/examples/ex09_design.py [DIR]``; the figure ``ex09_design.png`` goes to
``DIR``, else to ``$GELSHEETS_FIGURE_DIR``, else to ``docs/examples/figures/``.
"""
import matplotlib.pyplot as plt
import numpy as np

from comparison import design, load_scene
from comparison.inverse import CurvatureTarget, FreeVariable
from comparison.tables import RITZ_CURVATURE_MODEL, ritz_state
from fem3d.parameters import with_parameter
from platetheory.curvature import natural_curvature

from _output import output_directory

scene = load_scene("appendix_b")
target = CurvatureTarget(-30.0, -30.0)
result = design(scene, target, [FreeVariable("alpha", 0.5, 0.95)], margin=False)
alpha = result.values["alpha"]
final = result.steps[-1]
kappa, error = final.kappa[0], final.errors[0]

alphas = np.linspace(0.66, 0.95, 30)                     # the Ritz dome (its pitchfork is near 0.65)
ritz = []
for a in alphas:
    plate, bath = with_parameter(scene.plate, scene.bath, "alpha", a)
    kappa_o = natural_curvature(plate, bath, RITZ_CURVATURE_MODEL)
    ritz.append(-np.sign(kappa_o) * ritz_state(plate, bath, kappa_o).kappa_1)

fig, ax = plt.subplots(figsize=(6.4, 4.2))
ax.plot(alphas, ritz, color="0.5", label="Ritz plate (the reduced design)")
ax.axhspan(target.kappa_1 * (1 + target.tolerance), target.kappa_1 * (1 - target.tolerance), color="tab:green",
           alpha=0.2, label="target -30 1/m, 2 %")
steps = result.steps
ax.errorbar([s.values["alpha"] for s in steps], [s.kappa[0] for s in steps], yerr=[s.errors[0] for s in steps],
            fmt="o", color="tab:blue", label="3D solves of the correction")
for i, s in enumerate(steps, 1):
    ax.annotate(str(i), (s.values["alpha"], s.kappa[0]), textcoords="offset points", xytext=(6, -12))
slope = result.jacobian[0, 0]
span = np.array([-0.04, 0.04])
ax.plot(alpha + span, kappa + slope * span, color="tab:red", label=f"adjoint tangent, {slope:.0f} 1/m per unit")
ax.set_xlabel("alpha = G_t / G_b")
ax.set_ylabel("kappa_1 (1/m)")
ax.set_title("appendix-B square: a dome of -30 1/m by design")
ax.legend(fontsize=8, loc="lower right")
fig.tight_layout()
figure = output_directory() / "ex09_design.png"
fig.savefig(figure, dpi=100)
plt.close(fig)

print(f"reduced: alpha {result.reduced.values['alpha']:.4f} (Ritz {result.reduced.kappa_1:.2f} 1/m)")
for i, s in enumerate(steps, 1):
    print(f"3D step {i}: alpha {s.values['alpha']:.4f} -> {s.kappa[0]:.3f} +- {s.errors[0]:.2g} 1/m"
          f"{'  (met)' if s.met else ''}")
print(f"design alpha {alpha:.4f}: kappa_1 {kappa:.3f} +- {error:.2g} 1/m, stable {result.stable}; "
      f"{result.wall_time_s:.1f} s")
print(f"figure: {figure}")
