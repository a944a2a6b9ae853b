"""The boundary inputs read from the loop layout, and the re-exports of continuum.forcing."""
import numpy as np
import pytest

from continuum import direct, forcing, inputs, lifting, modal, responses
from continuum.shared.errors import TrackvibError
from continuum.shared.layout import LAYOUT


def test_inputs_of_the_paper_layout():
    # eqs (17)-(22): U_1(0), V_1(0), V_1(L_1) = V_2(0), V_4(L_4) = V_5(0), U_5(L_5), V_5(L_5)
    assert inputs.INPUTS == ("front_roadwheel_longitudinal_m", "front_roadwheel_transverse_m", "idler_transverse_m",
                             "sprocket_transverse_m", "rear_roadwheel_longitudinal_m", "rear_roadwheel_transverse_m")
    assert inputs.POLYGONAL_INPUT == {"front-roadwheel": 1, "idler": 2, "sprocket": 3, "rear-roadwheel": 5}
    assert inputs.HARMONIC_INPUT == {("front-roadwheel", "longitudinal"): 0, ("front-roadwheel", "transverse"): 1,
                                     ("rear-roadwheel", "longitudinal"): 4, ("rear-roadwheel", "transverse"): 5}
    assert inputs.VEHICLE_INPUTS == ("roadarm_front_rad", "roadarm_rear_rad", "polygonal_front_roadwheel_m",
                                     "polygonal_idler_m", "polygonal_sprocket_m", "polygonal_rear_roadwheel_m")
    assert len(inputs.output_names()) == 2 * LAYOUT.n_spans == 10


def test_prescribed_span_ends_follow_the_layout():
    ends = inputs.prescribed_span_ends()
    assert ends[0] == ((1, "start", "U"),) and ends[1] == ((1, "start", "V"),)
    assert ends[2] == ((1, "end", "V"), (2, "start", "V"))          # idler between spans 1 and 2
    assert ends[3] == ((4, "end", "V"), (5, "start", "V"))          # sprocket between spans 4 and 5
    assert ends[4] == ((5, "end", "U"),) and ends[5] == ((5, "end", "V"),)
    # the direct solve puts the inputs on the rows of R documented in continuum.circuit
    assert direct.input_rows() == ((0,), (1,), (2, 3), (14, 15), (18,), (19,))


def test_end_values_are_unit_inputs():
    v_start, v_end, u_first, u_last = lifting._end_values()
    assert v_start.sum() == v_end.sum() == 3 and u_first.sum() == u_last.sum() == 1
    assert v_start[2, 1] == v_end[2, 0] == 1 and v_start[3, 4] == v_end[3, 3] == 1


def test_roadarm_matrix_rows():
    g = inputs.roadarm_input_matrix(0.1, 0.2, 0.3, 0.4)
    np.testing.assert_array_equal(g[[0, 1, 4, 5]], [[0.1, 0], [0.2, 0], [0, 0.3], [0, 0.4]])
    assert not g[[2, 3]].any()
    with pytest.raises(TrackvibError, match="k_v5"):
        inputs.roadarm_input_matrix(0.1, 0.2, 0.3, float("nan"))


def test_harmonic_input_choices_name_the_roadwheels():
    with pytest.raises(TrackvibError, match="front-roadwheel"):
        inputs.harmonic_input_index("idler", "longitudinal")


def test_forcing_reexports_the_pieces():
    # the public names keep working through continuum.forcing, as the same objects
    for name in forcing.__all__:
        assert hasattr(forcing, name), name
    assert forcing.ModalForcedModel is modal.ModalForcedModel
    assert forcing.static_lifting is lifting.static_lifting
    assert forcing.HarmonicResponse is responses.HarmonicResponse
    assert forcing.polygonal_phasors is inputs.polygonal_phasors
    assert forcing._BASIS_CACHE is modal._BASIS_CACHE
    assert not hasattr(forcing, "N_WHEELS")


def test_split_outputs():
    y = np.arange(20.0).reshape(2, 10)
    v, t = responses.split_outputs(y)
    assert v.shape == t.shape == (2, 5) and t[0, 0] == 5
    v, t = responses.split_outputs(y.T, axis=0)
    assert v.shape == (5, 2) and t[0, 1] == 15
