#!/usr/bin/python3
"""A one-dimensional model of jamlab's integrator for a head-on contact, to
study the restitution error and its remedies without building the engine.

    scripts/restitution-model.py [--ratios 50,50.3,70.7,37.3,100] [--phases 40]

A sphere approaches a wall (m* = m) at unit speed; the linear spring-dashpot
of eq. 1 (tensile tail kept) acts while the overlap is positive. The scheme
is the engine's velocity Verlet (docs/physics.md, "Integration"): half kick,
drift, force with the dashpot fed the predicted velocity v(t+dt/2) + a(t)
dt/2, closing half kick. For t_c/dt in --ratios and --phases onset phases
(the fraction of a step at which the contact begins) it prints the worst
relative error of the measured restitution for e = 0.1, 0.5, 0.9, 0.99, at
t_c/50 alone and over all ratios, for four schemes:

  engine      the engine as it is (reproduces tests/validation's numbers:
              1.3-1.6e-3 at t_c/50 exactly, several percent otherwise)
  events      plus impulses that correct the two force jumps velocity Verlet
              samples at the wrong time: at the first contact sample the
              step's impulse is replaced by the trapezoid over the part of
              the step spent in contact (from the touch, where the dashpot
              jumps to C v); at the first open sample by the trapezoid up to
              the crossing, the force interpolated linearly to it
  implicit    the dashpot fed the new velocity v(t+dt) itself (the
              trapezoidal rule on the damping; here by fixed-point iteration)
  both        events + implicit

Both remedies depend only on the current state (overlap, half-step velocity,
the last force), so they could keep resume and thread independence. None is
in the engine; this model measures what each would buy (docs/physics.md,
"Accuracy of the restitution"). Exit codes: 0 ok, 2 bad usage.
"""
import argparse
import math
import sys


def damping_ratio(e):
    """zeta from the restitution coefficient (DESIGN.md)."""
    l = math.log(e)
    return -l / math.sqrt(math.pi ** 2 + l * l)


def restitution(e, ratio, phase, events=False, implicit=False):
    """Measured rebound / approach speed of one collision (m = k = 1, v0 = 1)."""
    zeta = damping_ratio(e)
    omega_d = math.sqrt(1.0 - zeta * zeta)
    t_c = math.pi / omega_d
    c = 2.0 * zeta
    dt = t_c / ratio
    h = 0.5 * dt
    x = dt * (3.0 + phase)  # gap: the contact begins `phase` of a step after step 3
    v, a = -1.0, 0.0
    in_contact = touched = False
    f_last = d_last = 0.0

    def law(d, v_half, a_old):
        """Contact force at overlap d with the dashpot's velocity prediction."""
        vp = v_half + h * a_old
        f = d - c * vp
        if implicit:  # converges geometrically: h c = zeta dt << 1
            for _ in range(4):
                vp = v_half + h * f
                f = d - c * vp
        return f

    for _ in range(int(5 * ratio) + 10):
        v += h * a  # v(t + dt/2)
        x += dt * v
        d = -x
        jump = 0.0  # extra impulse of the event corrections, this step only
        if d > 0.0:
            f = law(d, v, a)
            if events and not in_contact:
                phi = min(max(d / (-dt * v), 0.0), 1.0)  # part of the step in contact
                f_touch = -c * v  # the dashpot's jump at the touch (spring still 0)
                jump = phi * dt * 0.5 * (f_touch + f) - h * f
            in_contact = touched = True
            f_last, d_last = f, d
            a_new = f
        else:
            a_new = 0.0
            if events and in_contact:
                psi = d_last / (d_last - d)  # part of the step before the crossing
                f_ext = law(d, v, a)  # the law continued past the crossing
                f_cross = f_last + (f_ext - f_last) * psi
                jump = psi * dt * 0.5 * (f_last + f_cross) - h * f_last
            elif touched and not in_contact:
                return v  # free flight after the contact: v no longer changes
            in_contact = False
        a = a_new
        v += h * a + jump
    raise RuntimeError("the contact did not end")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ratios", default="50,50.3,70.7,37.3,100",
                    help="t_c/dt values, comma separated (default %(default)s)")
    ap.add_argument("--phases", type=int, default=40, help="onset phases per ratio (default %(default)s)")
    try:
        args = ap.parse_args()
        ratios = [float(r) for r in args.ratios.split(",")]
    except (SystemExit, ValueError) as err:
        if isinstance(err, SystemExit) and err.code == 0:
            raise
        print("restitution-model.py: bad arguments (see --help)", file=sys.stderr)
        sys.exit(2)
    if args.phases < 1 or any(r < 5 for r in ratios):
        print("restitution-model.py: need --phases >= 1 and every ratio >= 5", file=sys.stderr)
        sys.exit(2)
    phases = [(i + 0.5) / args.phases for i in range(args.phases)]
    schemes = {"engine": {}, "events": {"events": True}, "implicit": {"implicit": True},
               "both": {"events": True, "implicit": True}}
    print("worst |e_measured/e - 1| over %d onset phases; 'all' over t_c/dt in %s"
          % (args.phases, ",".join("%g" % r for r in ratios)))
    print("| scheme | " + " | ".join("e = %g at t_c/50 | all" % e for e in (0.1, 0.5, 0.9, 0.99)) + " |")
    print("|---|" + "---:|---:|" * 4)
    for name, kw in schemes.items():
        cells = []
        for e in (0.1, 0.5, 0.9, 0.99):
            at50 = max(abs(restitution(e, 50.0, p, **kw) / e - 1.0) for p in phases)
            worst = max(abs(restitution(e, r, p, **kw) / e - 1.0) for r in ratios for p in phases)
            cells += ["%.1e" % at50, "%.1e" % worst]
        print("| %s | %s |" % (name, " | ".join(cells)))


if __name__ == "__main__":
    main()
