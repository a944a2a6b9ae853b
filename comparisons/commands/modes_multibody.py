"""``trackvib modes --model multibody``: linearised modes of the exudyn chain models.

``--case test-span``: the 7-pitch test span (:mod:`multibody.rig`), statics solved and
checked, modes about the sagged state below ``--fmax`` (default 150 Hz), classified.
``--case circuit``: dispatched to :mod:`comparisons.commands.circuit_multibody` (``modes(args)``).
"""
from __future__ import annotations

from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive
from continuum.shared.params import load_test_span_meta

TEST_SPAN_FMAX_HZ = 150.0  # contract default (shared/notes/cli.md)


def circuit_command():
    """The command module of the multibody circuit (:mod:`comparisons.commands.circuit_multibody`)."""
    from comparisons.commands import circuit_multibody
    return circuit_multibody


def test_span_inputs(args) -> dict:
    """Validated test-span keyword arguments for :func:`multibody.rig.build_test_span`."""
    out = {}
    if getattr(args, "pitches", None) is not None:
        out["pitches"] = check_int("--pitches", args.pitches, 2)
    if getattr(args, "span_length", None) is not None:
        out["span_length_m"] = check_positive("--span-length", args.span_length, "m")
    if getattr(args, "tension", None) is not None:
        out["tension_n"] = check_positive("--tension", args.tension, "N")
    if getattr(args, "bending_stiffness", None) is not None:
        out["bending_stiffness_nm_per_rad"] = check_nonnegative("--bending-stiffness", args.bending_stiffness,
                                                                "N m/rad")
    return out


test_span_inputs.__test__ = False


def run(args) -> dict:
    if args.case == "circuit":
        return circuit_command().modes(args)
    from multibody import rig as ts

    fmax = TEST_SPAN_FMAX_HZ if args.fmax is None else check_positive("--fmax", args.fmax, "Hz")
    model = ts.build_test_span(**test_span_inputs(args))
    modes = ts.span_modes(model, fmax)
    meta = load_test_span_meta()
    first_long = modes.first_longitudinal_hz
    shape_v, shape_u = modes.pin_shapes(model)
    pins = model.chain.pin_positions(model.mbs)
    return {
        "model": "multibody",
        "case": "test-span",
        "frequencies_hz": [float(f) for f in modes.frequencies_hz],
        "kind": list(modes.kinds),
        "node_count": [int(n) for n in modes.node_counts],
        "static_tension_n": float(model.static_tension_n),
        "static_sag_m": float(model.static_sag_m),
        "pitches": int(model.pitches),
        "pitch_length_m": float(model.chain.pitch_length_m),
        "span_length_m": float(model.params.span_length_m),
        "bending_stiffness_nm_per_rad": float(model.chain.bushing.bending_stiffness_nm_per_rad),
        "fmax_hz": float(fmax),
        "first_longitudinal_hz": None if first_long is None else float(first_long),
        "longitudinal_measured_hz": float(meta["longitudinal_measured_hz"]),
        "pin_x_m": [float(v) for v in pins[:, 0]],
        "pin_y_m": [float(v) for v in pins[:, 1]],
        "shape_transverse": [[float(v) for v in row] for row in shape_v],
        "shape_longitudinal": [[float(v) for v in row] for row in shape_u],
    }


def table(result) -> str:
    if result.get("case") != "test-span":
        from comparisons.cli import format_table
        return format_table(result)
    lines = [f"multibody test span: {result['pitches']} pitches of {result['pitch_length_m']:.5g} m, "
             f"span {result['span_length_m']:.5g} m, k_t = {result['bending_stiffness_nm_per_rad']:g} N m/rad",
             f"static tension {result['static_tension_n']:.6g} N, mid-span sag {result['static_sag_m'] * 1e3:.4g} mm",
             f"{'mode':>4s} {'frequency_hz':>13s} {'kind':>13s} {'nodes':>6s}"]
    for i, (f, k, n) in enumerate(zip(result["frequencies_hz"], result["kind"], result["node_count"]), 1):
        lines.append(f"{i:4d} {f:13.4f} {k:>13s} {n:6d}")
    fl = result["first_longitudinal_hz"]
    lines.append(f"first longitudinal mode: {'none below fmax' if fl is None else f'{fl:.2f} Hz'} "
                 f"(paper measured ~{result['longitudinal_measured_hz']:g} Hz)")
    return "\n".join(lines)


def plot(result, args):
    if result.get("case") != "test-span":
        mod = circuit_command()
        if not hasattr(mod, "plot_modes"):
            raise TrackvibError("--plot is not available for modes --model multibody --case circuit")
        return mod.plot_modes(result, args)
    from comparisons.output import pyplot
    plt = pyplot()
    n = len(result["frequencies_hz"])
    fig, axes = plt.subplots(max(n, 1), 1, figsize=(6, 1.2 + 1.1 * max(n, 1)), sharex=True, squeeze=False)
    x = result["pin_x_m"]
    for i, ax in enumerate(axes[:, 0]):
        if i >= n:
            ax.text(0.5, 0.5, "no mode below fmax", ha="center", transform=ax.transAxes)
            continue
        ax.plot(x, result["shape_transverse"][i], "o-", ms=3, label="transverse (y)")
        ax.plot(x, result["shape_longitudinal"][i], "s--", ms=3, label="longitudinal (x)")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel(f"{result['frequencies_hz'][i]:.2f} Hz", fontsize=8)
        ax.set_yticks([])
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[0, 0].set_title(f"multibody test span: {result['pitches']} pitches, T = {result['static_tension_n'] / 1e3:.1f} kN"
                         f" (paper: longitudinal ~{result['longitudinal_measured_hz']:g} Hz)", fontsize=9)
    axes[-1, 0].set_xlabel("pin position along the chord, m")
    fig.tight_layout()
    return fig
