"""Hénon–Heiles Poincaré section x = 0 (rising), 300 points: the user
binary's `poincare` (with dop853 and with taylor) against heyoka.py (a Taylor integrator with event
detection), side by side, best of 15, each tolerance back to back, at several
tolerances, with each one's accuracy (the largest |h − h0| over the section
points) so that matched accuracy can be read off. Integration time only:
both JIT-compile first. Nothing asserts the timings.

    cargo build --release
    python3 -m venv /tmp/hey && /tmp/hey/bin/pip install heyoka numpy
    /tmp/hey/bin/python benches/henon_heiles_heyoka.py [path/to/mech]
"""
import json, os, subprocess, sys, tempfile, time
import numpy as np
import heyoka as hy

MECH = sys.argv[1] if len(sys.argv) > 1 else "target/release/mech"
E, Y0, N, REPEATS = 1 / 8, 0.1, 300, 15
VX0 = np.sqrt(2 * E - Y0**2 + 2 * Y0**3 / 3)


def energy(s):
    x, y, vx, vy = s
    return (vx**2 + vy**2) / 2 + (x**2 + y**2) / 2 + x**2 * y - y**3 / 3


def mech_section(tol, method="dop853"):
    src = f"""param E = 1/8, y0 = 0.1
coord x, y
L = (x'^2 + y'^2)/2 - (x^2 + y^2)/2 - x^2*y + y^3/3
init x = 0, y = y0, y' = 0, x' = sqrt(2*E - y0^2 + 2*y0^3/3)
simulate 10 method {method} rtol {tol} atol {tol}
""" + f"poincare x = 0 rising n {N}\n" * REPEATS
    with tempfile.NamedTemporaryFile("w", suffix=".mech", delete=False) as f:
        f.write(src)
    out = subprocess.run([MECH, "run", f.name, "--json"], capture_output=True, text=True, check=True).stdout
    os.unlink(f.name)
    sections = [o for o in json.loads(out)["outputs"] if "points" in o]
    times = [s["timing"]["integrate"] for s in sections]
    s = sections[-1]
    dev = max(abs(energy([p["state"][k] for k in ("x", "y", "x'", "y'")]) - E) for p in s["points"])
    return min(times), len(s["points"]), s["points"][-1]["t"], dev, s["steps"]


def heyoka_section(tol):
    x, y, vx, vy = hy.make_vars("x", "y", "vx", "vy")
    points = []

    def cb(ta, d_sgn):  # a terminal event: ta is at the crossing
        points.append(ta.state.copy())
        return len(points) < N  # go on until the N-th point

    ev = hy.t_event(x, callback=cb, direction=hy.event_direction.positive)
    ta = hy.taylor_adaptive(
        [(x, vx), (y, vy), (vx, -x - 2 * x * y), (vy, -y - x**2 + y**2)],
        [0.0, Y0, VX0, 0.0], tol=tol, t_events=[ev])
    times = []
    for _ in range(REPEATS):
        points.clear()
        ta.time = 0.0
        ta.state[:] = [0.0, Y0, VX0, 0.0]
        start = time.perf_counter()
        ta.propagate_until(1e5)
        times.append(time.perf_counter() - start)
    dev = max(abs(energy(p) - E) for p in points)
    return min(times), len(points), ta.time, dev


print(f"Hénon–Heiles E = 1/8, section x = 0 rising, {N} points, best of {REPEATS}")
print(f"{'':28}{'ms':>9}{'points':>8}{'t end':>13}{'max |h-h0|':>12}")


def show(name, ms, n, t, dev, note=""):
    print(f"{name:28}{ms*1e3:9.2f}{n:8d}{t:13.6f}{dev:12.1e}  {note}")


for tol in ("1e-10", "1e-12", "1e-14"):
    ms, n, t, dev, steps = mech_section(tol, "dop853")
    show(f"mech dop853 tol={tol}", ms, n, t, dev, f"({steps} steps)")
# Taylor against heyoka: each tolerance run back to back, so that both see
# the same load on the machine.
for tol in ("1e-9", "1e-11", "1e-13", "1e-15", "2.220446049250313e-16"):
    ms, n, t, dev, steps = mech_section(tol, "taylor")
    show(f"mech taylor tol={float(tol):.3g}", ms, n, t, dev, f"({steps} steps)")
    hms, n, t, dev = heyoka_section(float(tol))
    show(f"heyoka      tol={float(tol):.3g}", hms, n, t, dev, f"mech/heyoka = {ms / hms:.2f}")
