#!/usr/bin/python3
"""A one-dimensional model of jamlab's integrator for a head-on contact, to
study the restitution error and its remedies without building the engine.

    scripts/restitution-model.py [--ratios 50,50.3,70.7,37.3,100] [--phases 40]
                                 [--schemes engine,local,...] [--by-ratio]

A sphere approaches a wall (m* = m) at unit speed; the linear spring-dashpot
of eq. 1 (tensile tail kept) acts while the overlap is positive. The scheme
is the engine's velocity Verlet (docs/physics.md, "Integration"): half kick,
drift, force with the dashpot fed the predicted velocity v(t+dt/2) + a(t)
dt/2, closing half kick. For t_c/dt in --ratios and --phases onset phases
(the fraction of a step at which the contact begins) it prints the worst
relative error of the measured restitution for e = 0.1, 0.5, 0.9, 0.99, at
t_c/50 alone and over all ratios (with --by-ratio: at each ratio), for the
schemes named in --schemes (default all):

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
  calibrated  the engine with the dt-consistent damping alone: C_n scaled
              by exp(k2 tau^2 + k3 tau^3), tau = sqrt(k/m*) dt, so that the
              step map of a persistent contact decays by exactly e per half
              period (k2 = (20 zeta^2 - 11)/24, k3 = zeta (4 zeta^2 - 3)/4 for
              the predicted velocity; k2 = (1 - 4 zeta^2)/24, k3 = 0 for the
              implicit dashpot: series of the 3x3 and 2x2 maps' eigenvalues)
  local       calibrated + local-solution events: at the first contact
              sample the normal velocity is set to that of the exact
              isolated contact at the sampled overlap, u g(p), and the
              dashpot is fed it; at the first open sample to the exact
              crossing speed from the last closed sample, s G(q)
              (see local_onset and local_end; GUARD keeps the ordinary
              step where other forces dominate the step)
  local-implicit  the same events and calibration on the implicit dashpot

Every remedy depends only on the current state (overlap, half-step velocity,
the last force and overlap of the contact), so it could keep resume and
thread independence. `local` is what the engine runs for sphere contacts
with integration.contact_corrections (the default); there the last force is
rebuilt from the overlap and the velocities instead of stored, and the
series are not used beyond tau = 0.5. The other schemes are not in the
engine (docs/physics.md, "Accuracy of the restitution"). Exit codes: 0 ok,
2 bad usage.
"""
import argparse
import math
import sys

E_VALUES = (0.1, 0.5, 0.9, 0.99)
# The local events apply only while the other forces change the normal velocity
# by at most this fraction of the contact's speed in half a step (else the
# isolated-contact solution does not describe the step; the ordinary step is
# kept). Always true here (no other force); it matters in a packing.
GUARD = 0.5


def damping_ratio(e):
    """zeta from the restitution coefficient (DESIGN.md)."""
    l = math.log(e)
    return -l / math.sqrt(math.pi ** 2 + l * l)


def calibration_factor(zeta, tau, implicit):
    """C_num / C_n that makes the discrete map's restitution e (to O(tau^4)).

    tau = sqrt(k/m*) dt. From the series of the persistent-contact map's
    complex eigenvalue lambda = exp(s dt): arg(s) must be that of the exact
    -zeta + i sqrt(1 - zeta^2). The exponential keeps the factor positive at
    any dt; its tau^4 term differs from the exact series' by at most 0.14
    tau^4 (predicted velocity, 0.016 tau^4 implicit): < 6e-6 at t_c/50.
    """
    if implicit:
        k2, k3 = (1.0 - 4.0 * zeta * zeta) / 24.0, 0.0
    else:
        k2, k3 = (20.0 * zeta * zeta - 11.0) / 24.0, zeta * (4.0 * zeta * zeta - 3.0) / 4.0
    return math.exp(tau * tau * (k2 + k3 * tau))


def local_onset(u, d, omega, zeta, tau):
    """Normal speed of the exact isolated contact at overlap d, touched at speed u.

    p = omega d / u is the (dimensionless) depth; the series of the linear
    spring-dashpot's trajectory, inverted for the time, to third order:
    g(p) = 1 - 2 zeta p - p^2/2 - (2 zeta/3) p^3. In free flight p <= tau;
    the clamp only bounds a contact pushed in by other forces.
    """
    p = min(omega * d / u, tau)
    return u * (1.0 - p * (2.0 * zeta + p * (0.5 + p * 2.0 * zeta / 3.0)))


def local_end(s, d_last, omega, zeta, tau):
    """Crossing speed of the exact isolated contact from overlap d_last, separating at s.

    q = omega d_last / s; G(q) = 1 - 2 zeta q + q^2/2 + (zeta/3) q^3, the
    same series run backwards in time (zeta -> -zeta, solved for the
    crossing speed). q <= tau whenever the crossing lies inside the step.
    """
    q = min(omega * d_last / s, tau)
    return s * (1.0 + q * (-2.0 * zeta + q * (0.5 + q * zeta / 3.0)))


def restitution(e, ratio, phase, events=False, implicit=False, calibrated=False, local=False):
    """Measured rebound / approach speed of one collision (m = k = 1, v0 = 1)."""
    zeta = damping_ratio(e)
    omega_d = math.sqrt(1.0 - zeta * zeta)
    t_c = math.pi / omega_d
    c = 2.0 * zeta
    dt = t_c / ratio
    h = 0.5 * dt
    omega = 1.0  # sqrt(k/m*)
    tau = omega * dt
    if calibrated or local:
        c *= calibration_factor(zeta, tau, implicit)
    zeta_num = 0.5 * c  # C_num / (2 sqrt(m* k)): the events use the calibrated damping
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
            if local and not in_contact and v < 0.0 and abs(h * a) <= GUARD * -v:
                u = -v  # approach speed of the drift (the touch speed in free flight)
                p_contact = u - local_onset(u, d, omega, zeta_num, tau)  # the contact's impulse / m*
                f = d - c * (v + h * a + p_contact)  # the dashpot fed v(t+dt) of the exact contact
                jump = p_contact - h * f  # replaces the closing kick's h f
            elif events and not in_contact:
                phi = min(max(d / (-dt * v), 0.0), 1.0)  # part of the step in contact
                f_touch = -c * v  # the dashpot's jump at the touch (spring still 0)
                jump = phi * dt * 0.5 * (f_touch + f) - h * f
            in_contact = touched = True
            f_last, d_last = f, d
            a_new = f
        else:
            a_new = 0.0
            if local and in_contact:
                s = v - h * a  # full-step velocity at the last (closed) sample
                if s > 0.0 and abs(h * (a - f_last)) <= GUARD * s:
                    # the contact's impulse up to the crossing replaces the opening kick's h f_last
                    jump = local_end(s, d_last, omega, zeta_num, tau) - s - h * f_last
            elif events and in_contact:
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


SCHEMES = {
    "engine": {},
    "events": {"events": True},
    "implicit": {"implicit": True},
    "both": {"events": True, "implicit": True},
    "calibrated": {"calibrated": True},
    "local": {"local": True},
    "local-implicit": {"local": True, "implicit": True},
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ratios", default="50,50.3,70.7,37.3,100",
                    help="t_c/dt values, comma separated (default %(default)s)")
    ap.add_argument("--phases", type=int, default=40, help="onset phases per ratio (default %(default)s)")
    ap.add_argument("--schemes", default=",".join(SCHEMES),
                    help="schemes to tabulate, comma separated (default: all: %(default)s)")
    ap.add_argument("--by-ratio", action="store_true",
                    help="one row per scheme and ratio instead of t_c/50 and the worst over ratios")
    try:
        args = ap.parse_args()
        ratios = [float(r) for r in args.ratios.split(",")]
        names = args.schemes.split(",")
    except (SystemExit, ValueError) as err:
        if isinstance(err, SystemExit) and err.code == 0:
            raise
        print("restitution-model.py: bad arguments (see --help)", file=sys.stderr)
        sys.exit(2)
    if args.phases < 1 or any(not r >= 5 for r in ratios):
        print("restitution-model.py: need --phases >= 1 and every ratio >= 5", file=sys.stderr)
        sys.exit(2)
    unknown = [n for n in names if n not in SCHEMES]
    if unknown:
        print("restitution-model.py: unknown scheme %s (known: %s)" % (",".join(unknown), ",".join(SCHEMES)),
              file=sys.stderr)
        sys.exit(2)
    phases = [(i + 0.5) / args.phases for i in range(args.phases)]
    print("worst |e_measured/e - 1| over %d onset phases; 'all' over t_c/dt in %s"
          % (args.phases, ",".join("%g" % r for r in ratios)))
    if args.by_ratio:
        print("| scheme | t_c/dt | " + " | ".join("e = %g" % e for e in E_VALUES) + " |")
        print("|---|---:|" + "---:|" * len(E_VALUES))
    else:
        print("| scheme | " + " | ".join("e = %g at t_c/50 | all" % e for e in E_VALUES) + " |")
        print("|---|" + "---:|---:|" * len(E_VALUES))
    for name in names:
        kw = SCHEMES[name]
        worst = {(e, r): max(abs(restitution(e, r, p, **kw) / e - 1.0) for p in phases)
                 for e in E_VALUES for r in ratios}
        if args.by_ratio:
            for r in ratios:
                print("| %s | %g | %s |" % (name, r, " | ".join("%.1e" % worst[e, r] for e in E_VALUES)))
        else:
            cells = []
            for e in E_VALUES:
                at50 = max(abs(restitution(e, 50.0, p, **kw) / e - 1.0) for p in phases)
                cells += ["%.1e" % at50, "%.1e" % max(worst[e, r] for r in ratios)]
            print("| %s | %s |" % (name, " | ".join(cells)))


if __name__ == "__main__":
    main()
