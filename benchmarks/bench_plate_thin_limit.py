"""The plate rung against 3D as the sheet thins: curvatures, error bars, stability and cost.

The paper's square (G_b 1e7 Pa, alpha 0.7, beta 0.6, 1 cm) or disk (1 cm diameter) at each h/L:
``comparison.solve_scene_plate`` (Koiter plate of the drained laminate, default tolerance 1 %) and
``comparison.solve_scene`` (3D, the same tolerance, ``--imperfection 0.02`` so that an unstable
symmetric state is left along its lowest mode, as the plate solve does), each timed in this process
one after the other, after one untimed solve of each kind. Prints one Markdown row per thickness and,
last, a JSON list of the rows.

Usage: ``python benchmarks/bench_plate_thin_limit.py [--planform rectangle|disk]
[--ratios 0.07 0.05 0.03 0.02 0.01] [--no-3d]`` (about three minutes for the square on two cores).
"""

import argparse
import json
import time
import warnings

from _table import print_header, print_row
from comparison.plate import solve_scene_plate
from comparison.scene import Scene
from comparison.solve import solve_scene
from platetheory.models import bilayer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planform", choices=("rectangle", "disk"), default="rectangle")
    parser.add_argument("--ratios", type=float, nargs="+", default=[0.07, 0.05, 0.03, 0.02, 0.01])
    parser.add_argument("--no-3d", action="store_true")
    args = parser.parse_args(argv)
    print_header("h/L", "plate major", "plate minor", "plate stable", "rotation (rad)", "plate s",
                 "3D major", "3D minor", "3D mesh", "3D s", "major plate/3D - 1", "3D s / plate s")
    # one solve of each kind first, untimed: neither side's one-off set-up (imports, caches) lands on a row
    warm = Scene(bilayer(1e7, 0.7, 0.6, 7e-4, planform=args.planform), explicit_mesh=False)
    solve_scene_plate(warm)
    if not args.no_3d:
        solve_scene(warm, tolerance=0.05)
    rows = []
    for ratio in args.ratios:
        plate = bilayer(1e7, 0.7, 0.6, ratio * 1e-2, planform=args.planform)
        scene = Scene(plate, explicit_mesh=False)
        t0 = time.perf_counter()
        p = solve_scene_plate(scene)
        t_plate = time.perf_counter() - t0
        s = p.solution
        row = dict(h_over_l=ratio, plate_major=s.state.kappa_1, plate_major_error=s.errors["kappa_1"],
                   plate_minor=s.state.kappa_2, plate_minor_error=s.errors["kappa_2"], plate_stable=s.stable,
                   rotation=s.state.max_rotation, plate_s=t_plate, plate_dofs=s.levels[-1].dofs)
        cells = [f"{s.state.kappa_1:.5g} +- {s.errors['kappa_1']:.2g}",
                 f"{s.state.kappa_2:.4g} +- {s.errors['kappa_2']:.2g}", s.stable, f"{s.state.max_rotation:.2f}", f"{t_plate:.1f}"]
        if args.no_3d:
            cells += ["", "", "", "", "", ""]
        else:
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                f = solve_scene(scene, imperfection=0.02)
            t_3d = time.perf_counter() - t0
            st, err = f.state.state, f.state.estimate.errors
            # the 3D principal curvatures are not ordered by magnitude: compare major with major
            major, minor = sorted(("kappa_1", "kappa_2"), key=lambda q: abs(getattr(st, q)), reverse=True)
            k_major, k_minor = getattr(st, major), getattr(st, minor)
            row.update(fem_major=k_major, fem_major_error=err[major], fem_minor=k_minor, fem_minor_error=err[minor],
                       fem_stable=st.stable, fem_s=t_3d, fem_mesh=f"{st.elements_per_side}x{st.elements_per_layer}",
                       fem_dofs=st.dofs, major_difference=s.state.kappa_1 / k_major - 1)
            cells += [f"{k_major:.5g} +- {err[major]:.2g}", f"{k_minor:.4g} +- {err[minor]:.2g}",
                      f"{st.elements_per_side}x{st.elements_per_layer}", f"{t_3d:.1f}",
                      f"{s.state.kappa_1 / k_major - 1:+.2%}", f"{t_3d / t_plate:.1f}"]
        print_row(ratio, *cells)
        rows.append(row)
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
