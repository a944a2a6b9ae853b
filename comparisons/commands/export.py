"""``trackvib export [--modes N] [--out FILE.npz]``: the N-mode continuum model as a state-space system.

Writes (atomically, :func:`comparisons.output.atomic_path`) the arrays ``A``, ``B``, ``C``, ``D``,
``input_names``, ``output_names``, ``frequencies_hz``, ``damping_ratio``, ``D_acceleration``
(:func:`continuum.statespace.npz_arrays`) of the circuit with the paper's 5 % damping, plus
``roadarm_input_matrix`` (6 x 2: boundary inputs per roadarm angle [alpha_front, alpha_rear],
m/rad) and ``vehicle_input_matrix`` / ``vehicle_input_names`` (6 x 6: boundary inputs per
[alpha_front, alpha_rear, polygonal front roadwheel, idler, sprocket, rear roadwheel]; a vehicle
model uses ``B @ vehicle_input_matrix`` and ``D @ vehicle_input_matrix``).
"""
from __future__ import annotations

from pathlib import Path

from continuum.shared.errors import TrackvibError, check_int


def run(args) -> dict:
    from comparisons.output import atomic_path
    from continuum import forcing, statespace
    from continuum.shared import params

    modes = check_int("--modes", args.modes, 1)
    out = Path(args.out)
    if out.suffix != ".npz":
        raise TrackvibError(f"--out must name a .npz file, got {args.out!r}")
    circuit = params.load_circuit()
    model = forcing.model_for(circuit, modes, circuit.modal_damping_ratio)
    roadarm = forcing.roadarm_matrix_from_geometry()
    extra = {"roadarm_input_matrix": roadarm, "vehicle_input_matrix": forcing.vehicle_input_matrix(),
             "vehicle_input_names": list(forcing.VEHICLE_INPUTS)}
    with atomic_path(out) as tmp:
        with open(tmp, "wb") as fh:
            statespace.save_npz(model, fh, extra=extra)
    a, b, c, d = statespace.state_space_matrices(model)
    return {
        "out": str(out),
        "modes": int(modes),
        "states": int(a.shape[0]),
        "damping_ratio": float(model.damping_ratio),
        "input_names": list(model.input_names),
        "output_names": list(model.output_names),
        "vehicle_input_names": list(forcing.VEHICLE_INPUTS),
        "frequencies_hz": [float(x) for x in model.frequencies_rad_s / (2 * 3.141592653589793)],
    }


def table(result) -> str:
    freqs = ", ".join(f"{f:.3f}" for f in result["frequencies_hz"])
    return (f"wrote {result['out']}: {result['modes']} modes, {result['states']} states, "
            f"{len(result['input_names'])} inputs, {len(result['output_names'])} outputs\n"
            f"mode frequencies (Hz): {freqs}\ninputs: {', '.join(result['input_names'])}\n"
            f"outputs: {', '.join(result['output_names'])}")
