"""Right-hand side on a lattice at rest in a (tilted) hydrostatic state: the renormalised density
diffusion and the mirror ghosts keep it in equilibrium, the Molteni-Colagrossi variant does not."""

import numpy as np
import pytest

from campaign.scene import Scene, Sway, Tank
from campaign.sph.model import Model
from campaign.sph.neighbours import NeighbourLists
from campaign.sph.rates import Rates
from campaign.sph.settings import SPHSettings
from campaign.sph.state import lattice
from campaign.sph.sweeps import MODE_ALL, evaluate

N = 14
RHO0 = 1000.0


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def evaluate_lattice(model, x, y, u, v, rho, mass, fx=0.0, fy=-9.81):
    """One full right-hand-side evaluation of ``model`` for the particles given (fresh lists, no skin)."""
    nl = NeighbourLists(1.0, 1.0, model.support, 0.0)
    nl.rebuild(x, y)
    out = Rates.empty(x.size)
    evaluate(x, y, u, v, rho, mass, nl.parent, nl.mx, nl.my, nl.start, nl.nbr, fx, fy, model.prm, model.sw, MODE_ALL,
             out.dx, out.dy, out.du, out.dv, out.drho, out.lam, out.surface, out.acc2, out.numax, out.nudmax, out.dm,
             out.tu, out.tv, out.trho)
    return out


def rates_at_rest(diffusion, fx, fy=-9.81, strain=None):
    """Lattice in the hydrostatic state of the body force f = (fx, fy): p = rho0 f.(r - r_s) >= 0.

    ``strain`` = (a, b, c) gives the particles the divergence-free velocity u = (a x + b y, c x - a y)
    (1/s): the density is still hydrostatic, but the strain makes the dynamic diffusivity nu_delta
    of delta-LES nonzero (at rest it is zero, and its diffusion with it)."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    settings = SPHSettings.preset("reference", resolution=N, density_diffusion=diffusion, shifting="none")
    model = Model.build(scene, settings)
    st = lattice(model, RHO0)
    ref = np.array([0.0 if fx < 0 else 1.0, 0.35 + abs(fx) / 9.81 * 1.0])  # highest surface point
    # exact compressible hydrostatics of the linear EOS: d rho / rho = f.dr / c0^2
    rho = RHO0 * np.exp((fx * (st.x - ref[0]) + fy * (st.y - ref[1])) / model.sound_speed**2)
    mass = rho * model.dx * model.dy
    u, v = st.u, st.v
    if strain is not None:
        a, b, c = strain
        u, v = a * st.x + b * st.y, c * st.x - a * st.y
    return st, model, evaluate_lattice(model, st.x, st.y, u, v, rho, mass, fx, fy)


STRAIN = (0.03, 0.05, -0.01)
"""|D| = 0.10 1/s in the bulk: nu_delta = (6 R)^2 |D| from 0.026 m^2/s up to the cap 0.1 h c0 = 0.1
m^2/s (reached next to the walls and the surface, where the mirror and the truncated kernel change
the velocity gradient), so the pairwise harmonic means differ from pair to pair."""


@pytest.mark.parametrize("fx", [0.0, -0.8, 0.8])
@pytest.mark.parametrize("diffusion", ["antuono", "les"])
def test_corrected_diffusion_vanishes_for_hydrostatic_density(diffusion, fx):
    """The corrected flux cancels the linear part of rho exactly; what is left is the curvature of the
    exponential profile, rho0 kappa^2 with kappa = |f|/c0^2, times the diffusivity (delta h c0 or
    nu_delta), walls included. The diffusion is the density rate less that of the same strained
    lattice without diffusion (the divergence terms). Measured at N = 14: max |D| = 0.40 (fx = 0)
    and 0.41 (fx = +-0.8) nu rho0 kappa^2 for both variants, nu the largest diffusivity; bound 0.6
    (margin 1.5x). The uncorrected Laplacian (Molteni) at the same diffusivity gives 1100 (below)."""
    st, model, out = rates_at_rest(diffusion, fx, strain=STRAIN)
    _, _, plain = rates_at_rest("none", fx, strain=STRAIN)
    diffusion_rate = out.drho - plain.drho
    kappa2 = (fx**2 + 9.81**2) / model.sound_speed**4
    nu = 0.1 * model.h * model.sound_speed if diffusion == "antuono" else out.nudmax.max()
    if diffusion == "les":
        assert out.nudmax.min() > 0.2 * nu  # the strain gives every particle a diffusivity
    bound = 0.6 * nu * RHO0 * kappa2
    assert np.abs(diffusion_rate).max() < bound
    # failing on purpose: the Molteni-Colagrossi Laplacian of the same density, scaled to the same
    # diffusivity, does not cancel the linear part at the surface and walls and breaks the bound
    _, _, molteni = rates_at_rest("molteni", fx, strain=STRAIN)
    uncorrected = (molteni.drho - plain.drho) * nu / (0.1 * model.h * model.sound_speed)
    assert np.abs(uncorrected).max() > 100 * bound


def test_molteni_diffusion_is_not_hydrostatic():
    st, model, out = rates_at_rest("molteni", 0.0)
    scale = RHO0 * 9.81 / model.sound_speed**2 * model.h * model.sound_speed
    top = st.y > 0.35 - 2 * model.dr
    assert np.abs(out.drho[top]).max() > 1e-3 * scale


@pytest.mark.parametrize("fx", [0.0, 0.8])
def test_pressure_balances_the_body_force_next_to_walls(fx):
    """Below the top rows the pressure gradient (ghosts included) cancels f within 0.2 % of |f|,
    also in the rows and columns next to the walls, where half of the support is ghosts."""
    st, model, out = rates_at_rest("antuono", fx)
    acc = np.sqrt(out.acc2)
    deep = st.y < 0.35 - 4.5 * model.dr - 0.08 * 0.5  # below the surface rows, tilted surface included
    near_wall = deep & ((st.x < 2 * model.dr) | (st.x > 1 - 2 * model.dr) | (st.y < 2 * model.dr))
    assert near_wall.sum() > 10
    # the lattice moment M = 0.9992 I (test_sph_kernels) allows 0.08 %
    assert acc[deep].max() < 0.002 * np.hypot(fx, 9.81)


def test_les_closures():
    from campaign.sph.terms.les import eddy_viscosity, strain_rate_norm, van_driest

    gamma = 3.0  # pure shear u = (gamma y, 0): |D| = sqrt(2 D:D) = gamma
    assert strain_rate_norm(0.0, gamma, 0.0, 0.0) == pytest.approx(gamma, rel=1e-14)
    assert strain_rate_norm(1.0, 0.0, 0.0, -1.0) == pytest.approx(2.0, rel=1e-14)  # u = (x, -y)
    assert van_driest(0.0, 1.0, 1e-6, 26.0) == 0.0
    assert van_driest(1.0, 1.0, 1e-6, 26.0) == pytest.approx(1.0)
    assert van_driest(1e-4, 0.0, 1e-6, 26.0) == 0.0  # no tangential motion, no eddy viscosity
    assert eddy_viscosity(0.18, 0.02, 0.5, 4.0) == pytest.approx((0.18 * 0.02 * 0.5) ** 2 * 4.0)


@pytest.mark.parametrize("wall_strain", ["no_slip", "free_slip"])
def test_les_wall_strain_decides_whether_the_wall_shear_makes_eddy_viscosity(wall_strain):
    """Plug flow u = (0.2 m/s, 0) over the bottom, the bulk strain-free: with the no-slip ghosts'
    -u the rows next to the bottom see a shear of order 2u/dr and get nu_T >> nu, with the free-slip
    ghosts (normal component reversed, the tangential kept) they see none and nu_T = 0; the bulk
    has nu_T = 0 either way. Away from the side walls, whose normal the flow crosses."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    settings = SPHSettings.preset("reference", resolution=N, shifting="none", van_driest=False,
                                  les_wall_strain=wall_strain)
    model = Model.build(scene, settings)
    st = lattice(model, RHO0)
    u = np.full_like(st.x, 0.2)
    out = evaluate_lattice(model, st.x, st.y, u, np.zeros_like(u), st.rho, st.mass)
    away = (st.x > 2 * model.support) & (st.x < 1 - 2 * model.support)
    bottom = away & (st.y < model.dy)
    bulk = away & (st.y > model.support) & (st.y < 0.35 - 2 * model.support)
    nu = settings.viscosity
    assert bottom.sum() > 0 and bulk.sum() > 0
    np.testing.assert_allclose(out.numax[bulk], nu, rtol=1e-9)
    if wall_strain == "no_slip":
        assert out.numax[bottom].min() > 100 * nu
    else:
        np.testing.assert_allclose(out.numax[bottom], nu, rtol=1e-9)


@pytest.mark.parametrize("cap", [0.0, 0.1])
def test_dynamic_diffusion_coefficient_from_a_linear_velocity_field(cap):
    """u = (a x + b y, c x - a y): the renormalised gradient is exact, so in the interior
    nu_delta = (C_delta l)^2 |D| with |D| = sqrt(2 (2 a^2 + (b + c)^2 / 2)), l = R (the time-step
    diffusivity of each particle is the largest pair value, here uniform)."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    settings = SPHSettings.preset("reference", resolution=N, shifting="none", van_driest=False, c_delta_cap=cap)
    model = Model.build(scene, settings)
    st = lattice(model, RHO0)
    a, b, c = 0.3, 0.5, -0.1
    u = a * st.x + b * st.y
    v = c * st.x - a * st.y
    out = evaluate_lattice(model, st.x, st.y, u, v, st.rho, st.mass)
    d = np.sqrt(2 * (2 * a**2 + (b + c) ** 2 / 2))
    # the renormalised gradient is exact for a linear field up to the free surface; within R of a
    # wall the free-slip mirror is not the linear extension: keep i and its neighbours R away
    interior = (st.x > 2 * model.support) & (st.x < 1 - 2 * model.support) & (st.y > 2 * model.support)
    expected = (6.0 * model.support) ** 2 * d
    if cap:
        assert cap * model.h * model.sound_speed < expected  # the cap acts
        expected = cap * model.h * model.sound_speed
    np.testing.assert_allclose(out.nudmax[interior], expected, rtol=1e-9)


@pytest.mark.parametrize("vicinity", ["full", "tangential", "none"])
def test_shifting_under_a_flat_surface(vicinity):
    """Flat lattice at rest: the top row (free surface) is projected either way. The rows below it
    see a truncated kernel and are shifted up (out through the surface) unless the vicinity rule
    removes the normal part of their shift or all of it (with "full" the row under the surface rows
    moves up at 0.15 m/s at N = 14, in still water); deep down the lattice is unshifted."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    settings = SPHSettings.preset("reference", resolution=N, vicinity_shifting=vicinity)
    model = Model.build(scene, settings)
    st = lattice(model, RHO0)
    out = evaluate_lattice(model, st.x, st.y, st.u, st.v, st.rho, st.mass)
    top = st.y.max()
    depth = (top - st.y) / model.dr  # rows below the top row
    inner = (st.x > model.support) & (st.x < 1 - model.support)  # away from the side walls
    below = inner & (depth > 0.5) & (depth < 2.5)  # the two rows under the surface row
    scale = settings.velocity_scale * settings.shifting_clip
    assert np.abs(out.dy[inner & (depth < 0.5)]).max() < 1e-12 * scale  # surface row: tangential only
    assert np.abs(out.dy[inner & (depth > 5.5) & (st.y > model.support)]).max() < 1e-9 * scale
    if vicinity != "full":
        assert np.abs(out.dy[below]).max() < 1e-12 * scale
    else:
        assert out.dy[below].max() > 0.1 * scale and out.dy[below].min() >= 0.0  # pushed up, none down


@pytest.mark.parametrize("rule", ["tangential", "none"])
def test_surface_band_rule(rule):
    """Top two rows jittered sideways, at rest (so dx = u + du is the shift): in the free-surface
    band (lambda <= 0.75: the two top rows) the tangential rule keeps a sideways shift and
    ``none`` keeps nothing; the bulk is shifted the same way by either rule."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    results = {}
    for name in ("tangential", rule):
        settings = SPHSettings.preset("reference", resolution=N, surface_shifting=name)
        model = Model.build(scene, settings)
        st = lattice(model, RHO0)
        depth = (st.y.max() - st.y) / model.dr
        band = depth < 1.5
        st.x[band] += 0.2 * model.dr * np.sin(37.0 * st.x[band])  # a deterministic sideways jitter
        out = evaluate_lattice(model, st.x, st.y, st.u, st.v, st.rho, st.mass)
        results[name] = (out, band, depth, out.lam)
    out_t, band, depth, lam = results["tangential"]
    out_r = results[rule][0]
    in_band = band & (lam <= 0.75)
    assert in_band.sum() > 20
    scale = 2.0 * 0.5  # velocity_scale x shifting_clip (m/s)
    assert np.abs(out_t.dx[in_band]).max() > 1e-3 * scale  # the jitter is shifted back sideways
    if rule == "none":
        assert np.abs(out_r.dx[in_band]).max() == 0.0 and np.abs(out_r.dy[in_band]).max() == 0.0
    bulk = depth > 6.5
    np.testing.assert_array_equal(out_r.dx[bulk], out_t.dx[bulk])


def test_balanced_shifting_moves_no_mass_net():
    """A jittered lattice at rest (dx = u + du is the shift): Sun 2019's shift has a net sum(m du)
    (the floor's mirror ghosts and the unshifted surface rows do not balance the bulk's); the
    balanced law removes it to round-off by one uniform vector on the freely shifted particles and
    leaves the free-surface band and its vicinity as they were."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    outs = {}
    for law in ("sun2019", "sun2019_balanced"):
        model = Model.build(scene, SPHSettings.preset("reference", resolution=N, shifting=law))
        st = lattice(model, RHO0)
        rng = np.random.default_rng(7)
        st.x += 0.1 * model.dr * rng.uniform(-1.0, 1.0, st.x.size)
        st.y += 0.1 * model.dr * rng.uniform(-1.0, 1.0, st.y.size)
        outs[law] = evaluate_lattice(model, st.x, st.y, st.u, st.v, st.rho, st.mass)
    plain, bal = outs["sun2019"], outs["sun2019_balanced"]
    speed = np.abs(plain.dy).max()
    net = np.array([np.sum(st.mass * plain.dx), np.sum(st.mass * plain.dy)]) / np.sum(st.mass)
    assert abs(net[1]) > 1e-3 * speed  # there is a net to remove
    np.testing.assert_allclose([np.sum(st.mass * bal.dx), np.sum(st.mass * bal.dy)], 0.0,
                               atol=1e-12 * speed * np.sum(st.mass))
    moved = (bal.dx != plain.dx) | (bal.dy != plain.dy)
    kept = ~moved
    depth = (scene.tank.fill_depth - st.y) / model.dr
    assert kept.sum() > 2 * model.nx  # the band and its vicinity (at least two rows) are untouched
    assert depth[kept].max() < model.support / model.dr + 2.0  # ... and nothing deeper
    shift = np.c_[bal.dx - plain.dx, bal.dy - plain.dy][moved]
    np.testing.assert_allclose(shift, np.broadcast_to(shift[0], shift.shape), rtol=0, atol=1e-12 * speed)
    share = np.sum(st.mass[moved]) / np.sum(st.mass)
    np.testing.assert_allclose(shift[0], -net / share, rtol=1e-9, atol=1e-15)


def test_flow_law_scales_the_shift_with_the_largest_speed():
    """Jittered lattice, one particle moving at speed s, the rest at rest (dx - u is the shift):
    the flow law's shift is Sun 2019's times min(s, U_max) / U_max, particle for particle, so it
    vanishes in still water and equals Sun 2019's once the flow reaches U_max."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    u_max = SPHSettings().velocity_scale

    def shift(law, speed):
        model = Model.build(scene, SPHSettings.preset("reference", resolution=N, shifting=law))
        st = lattice(model, RHO0)
        rng = np.random.default_rng(11)
        st.x += 0.1 * model.dr * rng.uniform(-1.0, 1.0, st.x.size)
        st.y += 0.1 * model.dr * rng.uniform(-1.0, 1.0, st.y.size)
        st.u[st.u.size // 2] = speed
        out = evaluate_lattice(model, st.x, st.y, st.u, st.v, st.rho, st.mass)
        return np.c_[out.dx - st.u, out.dy - st.v]

    reference = shift("sun2019", 0.0)
    assert np.abs(reference).max() > 1e-3 * u_max  # the jitter is shifted
    assert np.abs(shift("sun2019_flow", 0.0)).max() == 0.0
    for speed in (0.05, 0.5):
        np.testing.assert_allclose(shift("sun2019_flow", speed), reference * speed / u_max,
                                   rtol=1e-9, atol=1e-12 * u_max)
    np.testing.assert_allclose(shift("sun2019_flow", 2.0 * u_max), reference, rtol=1e-9, atol=1e-12 * u_max)


def test_mass_flux_is_the_quasi_lagrangian_density_flux_times_the_volume():
    """Jittered lattice at rest with Sun 2019's shift: with the mass flux on, dm_i/dt is the particle's
    volume m_i/rho_i times the quasi-Lagrangian part of its density rate (the rate with those terms
    less the rate without them), the density rates are bit for bit those of fixed masses, and the
    fluxes between fluid particles cancel in pairs, so only the floor's and walls' mirror ghosts can
    leave a net, a small share of the fluxes (1.8e-5 here); off, or without shifting, dm is zero."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))

    def rates(**changes):
        model = Model.build(scene, SPHSettings.preset("reference", resolution=N, **changes))
        st = lattice(model, RHO0)
        rng = np.random.default_rng(5)
        st.x += 0.1 * model.dr * rng.uniform(-1.0, 1.0, st.x.size)
        st.y += 0.1 * model.dr * rng.uniform(-1.0, 1.0, st.y.size)
        return evaluate_lattice(model, st.x, st.y, st.u, st.v, st.rho, st.mass), st

    on, st = rates(mass_flux=True)
    fixed, _ = rates()
    without_ql, _ = rates(quasi_lagrangian=False)
    volume = st.mass / st.rho
    ql = fixed.drho - without_ql.drho
    assert np.abs(ql).max() > 0.0
    np.testing.assert_array_equal(on.drho, fixed.drho)
    np.testing.assert_allclose(on.dm, volume * ql, rtol=1e-9, atol=1e-9 * np.abs(volume * ql).max())
    # measured 1.8e-5 at N = 14 with this jitter (seed 5; seeds 6-8: 0.8e-5 ... 2.9e-5): bound 4e-5
    assert abs(on.dm.sum()) < 4e-5 * np.abs(on.dm).sum()
    assert np.all(fixed.dm == 0.0)
    assert np.all(rates(mass_flux=True, shifting="none")[0].dm == 0.0)


def test_body_force_remembers_recent_times_without_going_stale():
    """The force of the last few stage times is kept (BodyForce.CACHE_SIZE); times revisited after
    others, and more distinct times than the cache holds, still give the scene's own value."""
    from campaign.sph.terms.forcing import BodyForce

    scene = Scene.from_ratios(0.02, 1.044)
    force = BodyForce(scene)
    times = [0.0, 0.1, 0.1, 0.2, 0.05, 0.3, 0.4, 0.45, 0.0, 0.1, 0.7, 0.3]
    for t in times:
        fx, fy = force(t)
        assert fx == -float(scene.tank_acceleration(t)) and fy == -9.81
    assert len(force._recent) <= BodyForce.CACHE_SIZE
