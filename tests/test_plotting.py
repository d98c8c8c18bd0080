"""Figures (hbfric.plotting): files are written, axes labelled with units, the lock zone
marked, stick phases shaded (or their density drawn), stable solid / unstable dashed,
legend entries only for what is drawn.

The stability drawing is tested on synthetic branches (a Branch built here, and a
stand-in object with only the attributes the figure reads), so it does not depend on
the stability computation.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from hbfric import Track, ValidationError, preset
from hbfric.continuation import Branch, SpecialPoint
from hbfric.plotting import (
    _column_edges,
    hb_period_figure,
    map_figure,
    model_label,
    multiplier_figure,
    response_figure,
    save,
    stick_fraction_bins,
    time_history_figure,
)
from hbfric.timedomain import simulate


@pytest.fixture(scope="module")
def wagon():
    return preset("y25-empty")


@pytest.fixture(scope="module")
def stick_slip(wagon):
    return simulate(wagon, Track.harmonic(566e-6, 6.0), 0.5)


@pytest.fixture(scope="module")
def free(wagon):
    return simulate(wagon, Track.flat(), 2.0, u0=14 * wagon.lock_zone)


def _png(fig, tmp_path, name):
    p = save(fig, tmp_path / name)
    assert p.read_bytes()[:4] == b"\x89PNG"
    return p


def _legend_texts(fig):
    out = []
    for leg in fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]:
        out += [t.get_text() for t in leg.get_texts()]
    return out


# -- time histories --------------------------------------------------------------------
def test_axes_labelled_with_units_and_lock_zone(free):
    """Motion larger than the lock zone: u in mm with the dashed lines at +-z_l."""
    fig = time_history_figure(free, quantities=("u", "acc", "dq"))
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert any("(mm)" in s for s in labels)
    assert any("(m/s²)" in s for s in labels)
    assert any("(kN)" in s for s in labels)
    assert fig.axes[-1].get_xlabel() == "time $t$ (s)"
    ax = fig.axes[0]
    zl_mm = free.model.lock_zone * 1e3
    hlines = sorted(line.get_ydata()[0] for line in ax.get_lines() if line.get_linestyle() == "--")
    assert hlines == pytest.approx([-zl_mm, zl_mm])
    # the final stick (it stops) is shaded
    assert len(ax.patches) == int(np.sum(free.seg_phase == 0)) == 1


def test_small_motion_drawn_in_um_with_lock_zone_named(stick_slip):
    """|u| <= 25 um against z_l = 2.24 mm: drawn on its own scale, lock zone in the legend."""
    fig = time_history_figure(stick_slip, quantities=("u", "acc"))
    ax = fig.axes[0]
    assert "(µm)" in ax.get_ylabel()
    assert np.max(np.abs(ax.get_ylim())) < 100.0  # um: the motion fills the panel
    assert any("lock zone" in t and "off scale" in t for t in _legend_texts(fig))
    n_stick = int(np.sum(stick_slip.seg_phase == 0))
    assert len(ax.patches) == n_stick and n_stick >= 4


def test_dense_sticks_drawn_as_a_density_strip(wagon, tmp_path):
    """Fig. 5's regime (sticks of ~7 ms at 90 Hz over seconds): no moire of spans, a
    strip of the time stuck per bin, and a detail panel with every stick shaded."""
    traj = simulate(wagon, Track.harmonic(dither_amp_m=1.75e-6, dither_freq_hz=90.0), 3.0,
                    u0=14 * wagon.lock_zone)
    fig = time_history_figure(traj, detail=(2.0, 2.1))
    main, strip, detail = fig.axes[:3]
    assert len(main.patches) == 1  # only the mark of the detail window, no stick span
    assert "stuck (%)" in strip.get_ylabel()
    a, b = traj.seg_t0[traj.seg_phase == 0], traj.seg_t1[traj.seg_phase == 0]
    inside = (b > 2.0) & (a < 2.1)
    assert len(detail.patches) == int(inside.sum()) >= 8
    _png(fig, tmp_path, "dense.png")


def test_stick_fraction_bins_add_up_to_the_stick_time(wagon):
    """Independent of the binning: the stuck time summed over the bins equals the sum of
    the stick durations in the window (exact, from the event times)."""
    traj = simulate(wagon, Track.harmonic(dither_amp_m=1.75e-6, dither_freq_hz=90.0), 2.0,
                    u0=14 * wagon.lock_zone)
    t0, t1 = 0.3, 1.9
    edges, frac = stick_fraction_bins(traj, t0, t1, 37)
    st = traj.seg_phase == 0
    total = np.sum(np.clip(traj.seg_t1[st], t0, t1) - np.clip(traj.seg_t0[st], t0, t1))
    assert np.sum(frac * np.diff(edges)) == pytest.approx(total, rel=1e-12)
    assert np.all((frac >= 0) & (frac <= 1 + 1e-12))


def test_save_png_and_bad_suffix(stick_slip, tmp_path):
    _png(time_history_figure(stick_slip), tmp_path, "f.png")
    with pytest.raises(ValidationError, match="png"):
        save(time_history_figure(stick_slip), tmp_path / "f.jpg")


def test_unknown_quantity(stick_slip):
    with pytest.raises(ValidationError, match="quantities"):
        time_history_figure(stick_slip, quantities=("nope",))


# -- harmonic balance over one period ------------------------------------------------------
def test_hb_period_figure_has_difference_panels(wagon, tmp_path):
    from hbfric.harmonic_balance import HBOptions, solve_hb
    from hbfric.timedomain import steady_state

    track = Track.harmonic(566e-6, 6.0)
    sol = solve_hb(wagon, track, HBOptions(harmonics=7, tail=False))
    fig = hb_period_figure(sol, exact=steady_state(wagon, track))
    diffs = [ax.get_ylabel() for ax in fig.axes if "HB − exact" in ax.get_ylabel()]
    assert len(diffs) == 3
    assert all("(" in s and ")" in s for s in diffs)  # every difference has its unit
    # truncated H = 7 is off by ~10 um in u: the panel's unit says so
    assert "(µm)" in diffs[0]
    _png(fig, tmp_path, "hb.png")


# -- response curves and stability -----------------------------------------------------------
def _synthetic_branch(stable=None, special=(), freq=6.0, n=41, with_multipliers=False):
    """A branch over A = 0..3 at ``freq`` shaped like the Y25 one: locked to A = 1,
    stick-slip to 1.5, then sliding; values are made up, only their shape matters."""
    A = np.linspace(0.0, 3.0, n)
    topo = np.array(["locked" if a <= 1 else "stick-slip(2)" if a < 1.5 else "slip" for a in A], dtype=object)
    r = 2.3e-4 * (6.0 / freq) ** 2
    cols = {"A": A, "freq_hz": np.full(n, freq), "amp_m": A * r, "rms_acc_m_s2": 0.56 * A,
            "peak_acc_m_s2": 0.8 * A, "rms_dq_N": 1700 * np.minimum(A, 1.2), "peak_dq_N": 2400 * np.minimum(A, 1.0),
            "topology": topo}
    if stable is not None:
        cols["stable"] = np.asarray(stable, bool)
    if with_multipliers:
        mod = np.where(A <= 1, 1.0, 0.3 + 0.5 * A)
        cols["floquet_multipliers"] = np.stack([mod * np.exp(1j * A), mod * np.exp(-1j * A)], axis=1)
        cols["max_abs_multiplier"] = mod
    return Branch("A", cols, (), (), np.zeros((n, 1), complex), tuple(special), "end of range", "", {})


def _dashed(fig):
    return [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "unstable"]


def test_response_figure_unstable_dashed_and_bifurcation_legend(tmp_path):
    n = 41
    A = np.linspace(0.0, 3.0, n)
    stable = ~((A > 1.8) & (A < 2.4))
    special = (SpecialPoint("breakaway", 1.0, 1.0, ""), SpecialPoint("topology change", 1.5, 1.5, ""),
               SpecialPoint("period-doubling", 1.8, 1.8, ""), SpecialPoint("fold", 2.4, 2.4, ""))
    br6 = _synthetic_branch(stable, special)
    br9 = _synthetic_branch(None, (SpecialPoint("breakaway", 1.0, 1.0, ""),), freq=9.0)
    fig = response_figure([br6, br9], ["6 Hz", "9 Hz"], title="y25-empty: test")
    dashed = _dashed(fig)
    assert dashed and all(ln.get_linestyle() not in ("-", "solid") for ln in dashed)
    # the dashed lines cover exactly the unstable x range (plus the joining point)
    xs = np.concatenate([ln.get_xdata() for ln in dashed])
    assert xs.min() >= A[np.argmax(~stable)] - 3.0 / (n - 1) - 1e-12 and xs.max() <= 2.4 + 1e-12
    texts = _legend_texts(fig)
    for name in ("6 Hz", "9 Hz", "breakaway (A = 1)", "topology change", "period-doubling", "fold",
                 "stable", "unstable"):
        assert name in texts, name
    assert "Neimark-Sacker" not in texts and "symmetry-breaking" not in texts
    # one top axis of eta0 per frequency
    tops = [c.get_xlabel() for ax in fig.axes for c in ax.child_axes if "eta_0" in c.get_xlabel()]
    assert any("6 Hz" in s for s in tops) and any("9 Hz" in s for s in tops)
    _png(fig, tmp_path, "resp.png")


def test_response_figure_without_stability_or_folds(tmp_path):
    """No stability data: nothing dashed, the legend says so; no fold entry without a fold."""
    fig = response_figure([_synthetic_branch()], ["6 Hz"])
    assert not _dashed(fig)
    texts = _legend_texts(fig)
    assert "fold" not in texts and "unstable" not in texts
    assert "(stability not computed)" in texts
    _png(fig, tmp_path, "resp0.png")


def test_response_figure_reads_stable_from_a_stand_in():
    """Only the attributes the figure reads: ``parameter``, ``special``, ``meta``,
    columns by key, and ``stable`` as an attribute rather than a column."""
    br = _synthetic_branch()

    class StandIn:
        parameter, special, meta = "A", (), {}
        columns = br.columns
        stable = br["A"] < 2.0

        def __len__(self):
            return len(br)

        def __getitem__(self, key):
            return br.columns[key]

    assert _dashed(response_figure([StandIn()], ["6 Hz"]))


def test_response_figure_real_branch(wagon, tmp_path):
    from hbfric.continuation import continue_amplitude

    fig = response_figure([continue_amplitude(wagon, 6.0, 0.0, 2.0)], ["6 Hz"])
    assert "breakaway (A = 1)" in _legend_texts(fig)
    _png(fig, tmp_path, "real.png")


def test_multiplier_figure(tmp_path):
    br = _synthetic_branch(with_multipliers=True)
    fig = multiplier_figure(br)
    ax, axc = fig.axes[:2]
    assert any(np.allclose(ln.get_ydata(), 1.0) for ln in ax.get_lines() if ln.get_linestyle() == "--")
    circle = [ln for ln in axc.get_lines() if ln.get_label() == "unit circle"][0]
    assert np.allclose(np.hypot(circle.get_xdata(), circle.get_ydata()), 1.0)
    assert "(Hz)" in ax.get_xlabel() or "A" in ax.get_xlabel()
    _png(fig, tmp_path, "mult.png")
    with pytest.raises(ValidationError, match="Floquet"):
        multiplier_figure(_synthetic_branch())


# -- the stick-slip map ---------------------------------------------------------------------
def _synthetic_map(attractor=False):
    f = np.linspace(4.0, 12.0, 5)
    A = np.linspace(0.5, 3.0, 11)
    topo = np.array([["locked" if a <= 1 else "stick-slip(2)" if a < 1.5 else "slip" for _ in f] for a in A],
                    dtype=object)
    flags = {"hb": np.full(topo.shape, "valid", dtype=object),
             "describing": np.where(topo == "slip", "inaccurate", "invalid").astype(object)}
    m = SimpleNamespace(freq_hz=f, A=A, td_topology=topo, td_stick_fraction=np.zeros(topo.shape), flags=flags,
                        no_stick_closed_form_A=np.full(f.size, 1.45), no_stick_computed_A=np.full(f.size, 1.45),
                        meta={"model": preset("y25-empty").with_(mu_s=0.22, name="y25-empty+overrides").as_dict()})
    if attractor:
        att = np.array([["locked" if a <= 1 else "stick-slip" if a < 1.5 else "slip" for _ in f] for a in A],
                       dtype=object)
        att[6, 2] = "subharmonic 3"
        att[7, 3] = "several attractors"
        att[8, 4] = "no periodic attractor"
        m.attractor = att
    return m


def test_map_figure_with_attractor_panel(tmp_path):
    fig = map_figure(_synthetic_map(attractor=True))
    titles = [ax.get_title() for ax in fig.axes]
    assert any("from rest" in t for t in titles)
    assert sum(1 for ax in fig.axes if ax.axison) == 4  # exact, from rest, two methods
    texts = _legend_texts(fig)
    for name in ("from rest: subharmonic 3", "from rest: several attractors", "from rest: no periodic attractor",
                 "inaccurate (beyond tolerance)", "invalid (topology differs)"):
        assert name in texts, name
    assert "mu_s = 0.22" in fig._suptitle.get_text()
    _png(fig, tmp_path, "map_att.png")


def test_map_figure_without_attractor_uses_the_spare_cell_for_the_legend(tmp_path):
    fig = map_figure(_synthetic_map())
    axes_off = [ax for ax in fig.axes if not ax.axison]
    assert len(axes_off) == 1 and axes_off[0].get_legend() is not None
    _png(fig, tmp_path, "map.png")


def test_map_cells_end_on_the_breakaway_and_no_stick_boundaries():
    A = np.linspace(0.5, 3.0, 11)  # 0.75, 1.0 | 1.25 ... samples 0.25 apart
    cats = ["locked" if a <= 1 else "stick-slip" if a < 1.5 else "slip" for a in A]
    e = _column_edges(A, cats, 1.43)
    i_locked_top = max(i for i, c in enumerate(cats) if c == "locked")
    assert e[i_locked_top + 1] == 1.0  # no locked cell above A = 1
    i_ss_top = max(i for i, c in enumerate(cats) if c == "stick-slip")
    assert e[i_ss_top + 1] == 1.43
    assert np.all(np.diff(e) > 0)


def test_model_label_names_the_overrides():
    m = preset("y25-empty").with_(mu_s=0.22, N=9000.0, name="y25-empty+overrides")
    assert model_label(m) == "y25-empty (mu_s = 0.22, N = 9000 N)"
    assert model_label(preset("y25-empty")) == "y25-empty"


def test_hb_period_figure_draws_one_orbit_period_of_a_period2_solution(wagon, tmp_path):
    """A period-2 orbit (mu_s = 0.3, mu_k = 0.1, 1.2 Hz, A = 4: the stable period-2
    attractor from rest): the figure spans the orbit period 2 T, the HB curve is drawn
    over all of it, and it lies on the exact period-2 orbit (the difference in u is
    that of the balance, measured 1.5e-10 m, only where the base-frequency instants are
    used)."""
    from hbfric.harmonic_balance import HBOptions, solve_hb
    from hbfric.timedomain import steady_state

    model = wagon.with_(mu_s=0.3, mu_k=0.1)
    f = 1.2
    track = Track.harmonic(model.amplitude_for_ratio(4.0, f), f)
    exact = steady_state(model, track)
    assert exact.success and exact.period_multiple == 2
    sol = solve_hb(model, track, HBOptions(harmonics=50, period_multiple=2))
    assert sol.success and sol.period == pytest.approx(2 / f)
    fig = hb_period_figure(sol, exact=exact)
    ax_u = fig.axes[0]
    assert ax_u.get_xlim() == pytest.approx((0.0, 2 / f))
    assert "2 T" in fig.axes[-1].get_xlabel()
    t_hb = ax_u.get_lines()[0].get_xdata()
    assert t_hb.min() == 0.0 and t_hb.max() == pytest.approx(2 / f)
    du = fig.axes[1].get_lines()[0].get_ydata()  # HB - exact in u, in the panel's unit
    unit = fig.axes[1].get_ylabel().split("(")[-1].rstrip(")")
    scale = {"m": 1.0, "mm": 1e-3, "µm": 1e-6, "nm": 1e-9, "pm": 1e-12}[unit]
    assert np.nanmax(np.abs(du)) * scale < 1e-9
    _png(fig, tmp_path, "hb_period2.png")


def test_response_figure_hatches_where_the_wheel_unloads():
    from hbfric import continue_amplitude, preset
    from hbfric.plotting import response_figure

    br = continue_amplitude(preset("y25-empty"), 6.0, 250.0, 300.0)
    assert np.any(br["dq_over_q0"] >= 1) and np.any(br["dq_over_q0"] < 1)
    fig = response_figure([br], ["6 Hz"])
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert any("wheel unloads" in t for t in labels)


# ----------------------------------------------------------------------------------
# multi-DOF structures
# ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def two_dof_dlft():
    from hbfric.harmonic_balance import DLFTOptions
    from hbfric.harmonic_balance.mdof.dlft import solve_structure_dlft
    from hbfric.structure import y25_2dof

    return solve_structure_dlft(y25_2dof(), Track.harmonic(1e-3, 6.0), DLFTOptions(harmonics=25))


def test_structure_orbit_acceleration_is_the_balanced_series(two_dof_dlft):
    """Without the solver's detail the acceleration comes from the equation of motion on
    the harmonics of x and f; for a balanced solution (x_n = H(n w)(P_n - W f_n)) that is
    the series of the solution's own acc_harmonics, up to rounding (an independent path:
    the reconstruction never reads acc_harmonics)."""
    import dataclasses

    from hbfric import fourier
    from hbfric.plotting import structure_orbit

    sol = dataclasses.replace(two_dof_dlft, detail=None)
    t = np.linspace(0.0, sol.period, 301)
    orb = structure_orbit(sol, t)
    for i, d in enumerate(sol.response.dofs):
        ref = fourier.evaluate(d.acc_harmonics, sol.omega_base, t)
        # rounding of K x (8e6 N/m times 1e-3 m) against M x'' (a few N): ~1e-9 relative
        assert np.max(np.abs(orb["acc"][:, i] - ref)) <= 1e-8 * np.max(np.abs(ref)), d.name


def test_structure_period_figure_panels_units_and_sticks(two_dof_dlft, tmp_path):
    from hbfric.plotting import CONTACT_COLOURS, structure_period_figure

    fig = structure_period_figure(two_dof_dlft)
    axes = fig.axes
    assert len(axes) == 3  # carbody, frame, contact forces
    assert "carbody" in axes[0].get_ylabel() and "(m/s²)" in axes[0].get_ylabel()
    assert "frame" in axes[1].get_ylabel() and "(kN)" in axes[2].get_ylabel()
    assert "(s)" in axes[2].get_xlabel()
    # the contact's two stick intervals shaded in its colour on every panel
    from matplotlib.colors import to_rgba

    for ax in axes:
        spans = [p for p in ax.patches if np.allclose(p.get_facecolor()[:3], to_rgba(CONTACT_COLOURS[0])[:3])]
        assert len(spans) == 2
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "stick: lenoir" in labels
    assert save(fig, tmp_path / "p.png").stat().st_size > 10_000
    fig2 = structure_period_figure(two_dof_dlft, dofs=["frame"], quantity="x")
    assert len(fig2.axes) == 2 and "(mm)" in fig2.axes[0].get_ylabel()
    with pytest.raises(ValidationError, match="unknown DOF"):
        structure_period_figure(two_dof_dlft, dofs=["bogie"])


def test_structure_response_figure_from_a_sweep(two_dof_dlft, tmp_path):
    from hbfric.harmonic_balance import DLFTOptions
    from hbfric.harmonic_balance.mdof.dlft import solve_structure_dlft
    from hbfric.plotting import structure_response_figure

    s = two_dof_dlft.model
    sweep = [solve_structure_dlft(s, Track.harmonic(s.amplitude_for_ratio(A, 6.0), 6.0), DLFTOptions(harmonics=15))
             for A in (0.5, 1.2, 2.0, 3.0)]
    fig = structure_response_figure([sweep], ["6 Hz"], x="A")
    assert len(fig.axes) == 3
    assert "(m/s²)" in fig.axes[0].get_ylabel() and "stick fraction" in fig.axes[2].get_ylabel()
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    # each point's line style from its own Floquet verdict (None: drawn dotted and said so)
    verdicts = {x.stable for x in sweep}
    names = {True: "stable", False: "unstable", None: "stability not computed"}
    assert {names[v] for v in verdicts} <= set(labels)
    assert not ({names[v] for v in {True, False, None} - verdicts} & set(labels))
    # A = 0.5 locked, then stick-slip
    assert {"stick fraction: lenoir", "lenoir: locked", "lenoir: stick-slip"} <= set(labels)
    assert save(fig, tmp_path / "r.png").stat().st_size > 10_000


def test_structure_orbit_reads_the_exact_trajectory():
    """With a shooting solution the orbit is the solver's exact trajectory (keys
    ``xdot``/``xddot``), not a series: the absolute acceleration equals the detail's own
    ``acc`` (an independent output of the solver), jumps included."""
    pytest.importorskip("hbfric.timedomain.mdof.switching")
    from hbfric.plotting import structure_orbit
    from hbfric.structure import y25_2dof
    from hbfric.timedomain.mdof.shooting import StructureSteadyOptions, steady_state_structure

    ex = steady_state_structure(y25_2dof(), Track.harmonic(1e-3, 6.0), StructureSteadyOptions(n_harmonics=25))
    assert ex.success
    t = np.linspace(0.0, ex.period, 2001)
    ref = np.asarray(ex.detail.evaluate(t)["acc"]).T
    assert np.array_equal(structure_orbit(ex, t)["acc"], ref)
