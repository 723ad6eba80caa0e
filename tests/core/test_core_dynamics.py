"""Engine dynamics against independent references: energy conservation and balance, free
rigid-body rotation (scipy ODE of Euler's equations), a flat clump rocking to rest on its flat
side, mesh walls (no double contacts at shared edges and vertices, concave corners), moving
walls (Galilean invariance), contact reduction.

All scenes use the same set of material pairs so that one generated kernel serves the file.
"""

import math

import numpy as np
import pytest
import trimesh
from scipy.integrate import solve_ivp

from producedem.core import motion
from producedem.core.rigid import matrix_from_quat
from producedem.core.simulation import Simulation

R = 0.035
RHO = 778.0
E_AW = 2.87e6
MASS = RHO * 4 / 3 * math.pi * R**3


def std_pairs(sim: Simulation) -> Simulation:
    kk = {"E_star": E_AW, "c_n": 3.51e-3}
    mt = {"G_star": 565e3, "friction": 0.34}
    sim.set_pair("ball", "wall", "kuwabara_kono", kk, "mindlin", mt)
    sim.set_pair("ball", "ball", "kuwabara_kono", {"E_star": 2.18e6, "velocity_dependent": True},
                 "mindlin", {"G_star": 429e3, "friction": 0.26})
    sim.set_pair("prox", "wall", "kuwabara_kono", kk, "mindlin", mt, reduction="proximity")
    sim.set_pair("single", "wall", "kuwabara_kono", kk, "mindlin", mt, reduction="single")
    sim.set_pair("elastic", "wall", "hertz", {"E_star": E_AW}, "none")
    sim.set_pair("elastic", "elastic", "hertz", {"E_star": 2.18e6}, "none")
    return sim


def hertz_peak(m, r, e_star, v):
    """Closed-form Hertz impact peak force [N] (Johnson 1985)."""
    kn = 4 / 3 * e_star * math.sqrt(r)
    dmax = (15 * m * v * v / (16 * e_star * math.sqrt(r))) ** 0.4
    return kn * dmax**1.5


def test_elastic_bouncing_conserves_energy_over_100_bounces():
    h = 2e-3
    v = math.sqrt(2 * 9.81 * h)
    # 100 steps per contact: with the minimum 50 the error after 100 bounces is 2.1e-4 m g h
    # (it comes from the first step of each contact, where the force starts as delta^1.5).
    sim = std_pairs(Simulation(max_impact_speed=v, steps_per_contact=100))
    sim.add_plane((0, 0, 0), (0, 0, 1))
    sim.add_sphere((0, 0, R + h), R, density=RHO, material="elastic")
    sim.prepare()
    e0 = sim.energies()["total"]
    scale = MASS * 9.81 * h  # the energy that is exchanged in each bounce
    bounces = []
    errs = []
    state = {"in": False}

    def cb(s):
        touching = len(s.contacts()["id"]) > 0
        if touching and not state["in"]:
            bounces.append(s.time)
        state["in"] = touching
        if not touching:  # in flight: the bounce is over, what was lost is lost
            errs.append(abs(s.energies()["total"] - e0) / scale)

    # The bounce period of an elastic ball is that of free flight plus the Hertz contact time.
    tc = 2.868 * (MASS**2 / (R * E_AW**2 * v)) ** 0.2
    period = 2 * v / 9.81 + tc
    sim.run(duration=100.5 * period, callback=cb, callback_every=5)
    assert len(bounces) >= 100
    assert max(errs) < 1e-4
    assert np.mean(np.diff(bounces)) == pytest.approx(period, rel=0.01)


def test_damped_oblique_bounces_close_the_energy_balance():
    sim = std_pairs(Simulation(max_impact_speed=1.5))
    sim.add_plane((0, 0, 0), (0, 0, 1))
    sim.add_sphere((0, 0, R + 0.05), R, density=RHO, material="ball", velocity=(0.6, 0.2, 0),
                   angular_velocity=(3.0, -20.0, 1.0))
    sim.prepare()
    e0 = sim.energies()
    assert e0["dissipated_normal"] == 0 and e0["dissipated_friction"] == 0
    sim.run(duration=0.6)
    e = sim.energies()
    lost = e0["total"] - (e["kinetic"] + e["potential"] + e["elastic"])
    assert e["dissipated_normal"] > 0.05 * lost and e["dissipated_friction"] > 0.05 * lost
    # The balance closes: kinetic + potential + elastic + dissipated stays the initial energy.
    assert abs(e["total"] - e0["total"]) < 2e-3 * lost


def test_free_asymmetric_body_follows_euler_equations():
    """Torque-free rotation of an asymmetric rigid body (tumbling about all three axes) vs
    scipy's solution of Euler's equations in the principal frame."""
    inertia = np.array([1.0e-4, 2.0e-4, 3.0e-4])
    w0_body = np.array([3.0, 10.0, 2.0])
    sim = std_pairs(Simulation(gravity=(0, 0, 0), dt=1e-4))
    peb = [[0, 0, 0, 0.02]]
    ang = 0.3
    q = np.array([math.cos(ang / 2), math.sin(ang / 2), 0.0, 0.0])
    rm = matrix_from_quat(q)
    sim.add_clump((0, 0, 0), peb, 0.1, inertia, 0.02, orientation=q, material="ball",
                  angular_velocity=rm @ w0_body)
    sim.run(duration=1.0)

    def euler(t, w):
        i1, i2, i3 = inertia
        return [(i2 - i3) / i1 * w[1] * w[2], (i3 - i1) / i2 * w[2] * w[0],
                (i1 - i2) / i3 * w[0] * w[1]]

    ref = solve_ivp(euler, (0, sim.time), w0_body, rtol=1e-11, atol=1e-12).y[:, -1]
    r_end = matrix_from_quat(sim.orientations[0])
    w_body = r_end.T @ sim.angular_velocities[0]
    assert np.allclose(w_body, ref, atol=2e-3 * np.linalg.norm(w0_body))
    # The splitting is symplectic: the rotational energy stays within a small bound.
    e0 = 0.5 * np.sum(inertia * w0_body**2)
    assert sim.energies()["kinetic_rotational"] == pytest.approx(e0, rel=1e-5)


@pytest.mark.parametrize("spin", [40.0, 9000.0])
def test_free_sphere_turns_about_its_constant_angular_velocity(spin):
    """A free sphere keeps omega and turns by |omega| t about it: the orientation against the
    closed-form quaternion exp(omega t / 2) q0, for a slow spin and for one fast enough (0.09
    rad per half step) to leave the series branch of rigid.cos_sinc."""
    dt = 2e-5
    w = spin * np.array([0.36, -0.48, 0.8])
    q0 = np.array([math.cos(0.2), 0.0, math.sin(0.2), 0.0])
    sim = std_pairs(Simulation(gravity=(0, 0, 0), dt=dt))
    inertia = 0.4 * MASS * R * R
    sim.add_clump((0, 0, 0), [[0, 0, 0, R]], MASS, [inertia] * 3, R, orientation=q0,
                  material="ball", angular_velocity=tuple(w))
    sim.run(steps=3000)
    t = 3000 * dt
    half = 0.5 * spin * t
    axis = w / spin
    r = np.array([math.cos(half), *(math.sin(half) * axis)])
    w_, x_, y_, z_ = r
    ref = np.array([[w_, -x_, -y_, -z_], [x_, w_, -z_, y_], [y_, z_, w_, -x_],
                    [z_, -y_, x_, w_]]) @ q0
    assert np.allclose(sim.angular_velocities[0], w, rtol=1e-14, atol=0)
    # rounding accumulates over the steps' products: ~1e-16 per step
    assert np.allclose(sim.orientations[0], ref, atol=3000 * 4e-16)


def _disc_clump(r=0.01, spacing=0.018):
    """Seven pebbles in a hexagon in the body x-y plane: a flat body, disc normal = body z."""
    pts = [[0.0, 0.0, 0.0]] + [[spacing * math.cos(a), spacing * math.sin(a), 0.0]
                               for a in np.arange(6) * math.pi / 3]
    pts = np.array(pts)
    m1 = RHO * 4 / 3 * math.pi * r**3
    i_own = 0.4 * m1 * r * r
    ixx = sum(i_own + m1 * (p[1] ** 2 + p[2] ** 2) for p in pts)
    iyy = sum(i_own + m1 * (p[0] ** 2 + p[2] ** 2) for p in pts)
    izz = sum(i_own + m1 * (p[0] ** 2 + p[1] ** 2) for p in pts)
    peb = np.column_stack([pts, np.full(7, r)])
    return peb, 7 * m1, np.array([ixx, iyy, izz]), r * 7 ** (1 / 3)


def test_flat_clump_rocks_to_rest_on_its_flat_side():
    peb, m, inertia, req = _disc_clump()
    sim = std_pairs(Simulation(max_impact_speed=1.0))
    sim.add_plane((0, 0, 0), (0, 0, 1))
    tilt = math.radians(35)
    q = np.array([math.cos(tilt / 2), math.sin(tilt / 2), 0, 0])
    sim.add_clump((0, 0, 0.04), peb, m, inertia, req, orientation=q, material="ball")
    sim.run(duration=1.5)
    axis = matrix_from_quat(sim.orientations[0])[:, 2]
    assert abs(axis[2]) > 0.9995  # disc normal vertical: lying flat
    assert np.linalg.norm(sim.velocities[0]) < 1e-3
    # Rests on its pebbles: height = pebble radius minus the static Hertz overlap of ~1/7 of
    # the weight per pebble (upper bound: the full radius).
    z = sim.positions[0, 2]
    assert 0.0095 < z < 0.01
    c = sim.contacts()
    assert c["acting"].sum() == 7
    assert c["force"][:, 2].sum() == pytest.approx(m * 9.81, rel=1e-3)


def test_proximity_and_single_reduction():
    """Three pebbles 3 mm apart (the first at the centre of mass) touch the floor together:
    proximity (7.5 mm) and single let only the first act; 'all' lets all three act. The body
    rests in each case (the acting contact is under the centre of mass)."""
    r = 0.01
    peb = np.array([[0.0, 0, 0, r], [-0.003, 0, 0, r], [0.003, 0, 0, r]])
    m = 3 * RHO * 4 / 3 * math.pi * r**3
    i0 = 0.4 * m * r * r
    inertia = np.array([i0, i0 + m * 6e-6, i0 + m * 6e-6])
    out = {}
    for mat in ("prox", "single", "ball"):
        sim = std_pairs(Simulation(max_impact_speed=0.5))
        sim.add_plane((0, 0, 0), (0, 0, 1))
        sim.add_clump((0, 0, r + 1e-4), peb, m, inertia, 0.012, material=mat)
        sim.run(duration=0.3)
        c = sim.contacts()
        out[mat] = (len(c["id"]), c["pebble_a"][c["acting"]].tolist(), c["force"][:, 2].sum())
    assert out["prox"][0] == 3 and out["prox"][1] == [0]
    assert out["single"][0] == 3 and out["single"][1] == [0]
    assert out["ball"][0] == 3 and out["ball"][1] == [0, 1, 2]
    for mat in out:
        assert out[mat][2] == pytest.approx(m * 9.81, rel=2e-3)


def _tipping_dumbbell(mat, sim):
    """Two 10 mm pebbles 5 mm apart (inside the 7.5 mm proximity radius), the body's centre
    of mass over pebble B, tilted so that pebble A touches the floor first."""
    r = 0.01
    peb = np.array([[-0.0025, 0, 0, r], [0.0025, 0, 0, r]])
    m = 2 * RHO * 4 / 3 * math.pi * r**3
    # centre of mass over B: shift the pebbles so that B sits under the body origin
    peb[:, 0] -= 0.0025
    i0 = 0.4 * m * r * r
    inertia = np.array([i0, i0 + m * 12.5e-6, i0 + m * 12.5e-6])
    tilt = math.radians(-6.0)  # B higher than A by 5 mm * sin(6 deg) = 0.52 mm
    q = (math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0)
    sim.add_plane((0, 0, 0), (0, 0, 1))
    sim.add_clump((0, 0, r + 1e-4 + 0.005 * math.sin(-tilt)), peb, m, inertia, 0.0126,
                  material=mat, orientation=q)
    return m


@pytest.mark.parametrize("mat", ["prox", "single"])
def test_reduction_hands_the_contact_to_the_deepest_member(mat):
    """A body that touches down on pebble A and then tips onto pebble B (within the proximity
    radius of A's contact, under the centre of mass) must rest on B with the static Hertz
    overlap of its weight: B's contact, suppressed when it formed, takes over the acting role,
    the id, the history and the ledger row of A's contact (one contact, one bruise). Before the
    hand-over existed, B sank into the floor without force until the runaway-overlap stop."""
    sim = std_pairs(Simulation(max_impact_speed=0.5))
    m = _tipping_dumbbell(mat, sim)
    first = {}

    def cb(s):
        c = s.contacts()
        if c["acting"].any() and "id" not in first:
            first["id"] = int(c["id"][c["acting"]][0])
            first["pebble"] = int(c["pebble_a"][c["acting"]][0])

    sim.run(duration=0.4, callback=cb, callback_every=1)
    c = sim.contacts()
    assert first["pebble"] == 0  # A touched first
    assert c["pebble_a"][c["acting"]].tolist() == [1]
    assert c["id"][c["acting"]].tolist() == [first["id"]]
    # static Hertz overlap of the weight on B (R* = the body's volume-equivalent radius)
    w = m * 9.81
    d_static = (3 * w / (4 * E_AW * math.sqrt(0.0126))) ** (2 / 3)
    assert c["overlap"][c["acting"]][0] == pytest.approx(d_static, rel=0.02)
    assert c["overlap"].max() <= d_static * 1.02
    assert c["force"][:, 2].sum() == pytest.approx(w, rel=2e-3)


def _flat_mesh(n=4, size=0.4):
    v, f = [], []
    xs = np.linspace(-size / 2, size / 2, n + 1)
    for j in range(n + 1):
        for i in range(n + 1):
            v.append([xs[i], xs[j], 0.0])
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            b, c, d = a + 1, a + n + 1, a + n + 2
            f += [[a, b, d], [a, d, c]]
    return trimesh.Trimesh(np.array(v), np.array(f), process=False)


@pytest.mark.parametrize("where", ["face", "edge", "vertex"])
def test_mesh_impact_matches_hertz_without_double_contacts(where):
    """A frictionless elastic sphere hitting a flat mesh on a face, on a shared edge or on a
    vertex shared by six facets peaks at the closed-form Hertz force (one contact)."""
    mesh = _flat_mesh()
    x = {"face": (0.03, 0.07), "edge": (0.05, 0.0), "vertex": (0.0, 0.0)}[where]
    v = 0.8
    sim = std_pairs(Simulation(gravity=(0, 0, 0), max_impact_speed=v, steps_per_contact=400))
    sim.add_mesh_wall(mesh)
    sim.add_sphere((x[0], x[1], R + 1e-6), R, density=RHO, material="elastic",
                   velocity=(0, 0, -v))
    peak = {"f": 0.0, "n": 0}

    def cb(s):
        c = s.contacts()
        peak["f"] = max(peak["f"], c["force_normal"].sum())
        peak["n"] = max(peak["n"], len(c["id"]))

    sim.run(steps=600, callback=cb, callback_every=1)
    assert peak["n"] == 1
    assert peak["f"] == pytest.approx(hertz_peak(MASS, R, E_AW, v), rel=2e-3)
    assert sim.velocities[0, 2] == pytest.approx(v, rel=2e-3)


def test_sphere_in_concave_groove_touches_both_faces():
    """A sphere resting in a 90 degree V groove (a four-facet mesh) touches each face once:
    two symmetric contacts that together carry its weight."""
    L = 0.3
    h = 0.1
    v = np.array([[-L, -h, h], [L, -h, h], [-L, 0, 0], [L, 0, 0], [-L, h, h], [L, h, h]])
    f = np.array([[0, 2, 1], [1, 2, 3], [2, 4, 3], [3, 4, 5]])
    mesh = trimesh.Trimesh(v, f, process=False)
    sim = std_pairs(Simulation(max_impact_speed=0.5))
    sim.add_mesh_wall(mesh)
    sim.add_sphere((0.01, 0, R * math.sqrt(2) + 1e-4), R, density=RHO, material="ball")
    sim.run(duration=0.4)
    c = sim.contacts()
    assert len(c["id"]) == 2
    assert c["force_normal"][0] == pytest.approx(c["force_normal"][1], rel=1e-3)
    assert c["force"][:, 2].sum() == pytest.approx(MASS * 9.81, rel=1e-3)
    assert np.linalg.norm(sim.velocities[0]) < 1e-3


def test_moving_plane_launches_sphere_galilean():
    """An elastic frictionless sphere at rest hit by a plane moving at v leaves at 2 v."""
    v = 0.5
    sim = std_pairs(Simulation(gravity=(0, 0, 0), max_impact_speed=v, steps_per_contact=200))
    sim.add_plane((0, 0, -1e-4), (0, 0, 1), motion=motion.constant_velocity((0, 0, v)))
    sim.add_sphere((0, 0, R), R, density=RHO, material="elastic")
    sim.run(duration=0.05)
    assert sim.velocities[0, 2] == pytest.approx(2 * v, rel=2e-3)


def test_kinematic_body_follows_its_motion():
    sim = std_pairs(Simulation(gravity=(0, 0, 0), dt=1e-4))
    m = motion.sine((0, 0, 1), 8.5, peak_acceleration=3 * 9.81)
    sim.add_sphere((0, 0, 0), R, density=RHO, material="ball", mode="kinematic", motion=m)
    sim.add_sphere((0.5, 0, 0), R, density=RHO, material="ball")
    sim.run(steps=1234)
    a = 3 * 9.81 / (2 * math.pi * 8.5) ** 2
    w = 2 * math.pi * 8.5
    t = sim.time
    assert sim.positions[0, 2] == pytest.approx(a * math.sin(w * t), abs=1e-12)
    assert sim.velocities[0, 2] == pytest.approx(a * w * math.cos(w * t), abs=1e-12)
