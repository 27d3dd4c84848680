"""The configuration table (rg_config_param_*) from Python: every field once, in order, with the defaults
rg_config_init writes; setting by name checks kind and range and names the parameter on error."""

import math

import pytest

import reactive_grasp as rg


def test_the_table_lists_every_field_in_order_with_its_default():
    params = rg.Config.params()
    assert [p.name for p in params] == list(rg.Config.fields())
    cfg = rg.Config()
    for p in params:
        assert p.default_value == float(getattr(cfg, p.name)), p.name
        assert p.min_value <= p.default_value <= p.max_value, p.name
        assert p.doc and isinstance(p.kind, rg.ParamKind)
    assert rg.Config.param("alpha_max_m_s").unit == "m/s"
    assert rg.Config.param("virtual_orientation").kind == rg.ParamKind.BOOL
    assert rg.Config.param("window_half_size").kind == rg.ParamKind.INTEGER


def test_set_by_name_changes_the_field_and_get_reads_it():
    cfg = rg.Config()
    cfg.set("alpha_max_m_s", 0.2)
    assert cfg.alpha_max_m_s == 0.2 and cfg.get("alpha_max_m_s") == 0.2
    cfg.set("virtual_orientation", 1.0)
    assert cfg.virtual_orientation is True and cfg.get("virtual_orientation") == 1.0
    cfg.set("window_half_size", 7)
    assert cfg.window_half_size == 7
    cfg.validate()
    rg.Controller(rg.Model.panda(), cfg)


@pytest.mark.parametrize(
    "name,value",
    [("alpha_max_m_s", -1.0), ("alpha_max_m_s", math.nan), ("window_half_size", 2.5), ("virtual_orientation", 0.5)],
)
def test_a_bad_value_raises_naming_the_parameter_and_leaves_the_config(name, value):
    cfg = rg.Config()
    before = cfg.as_dict()
    with pytest.raises(rg.Error) as e:
        cfg.set(name, value)
    assert name in e.value.message and e.value.function == "rg_config_set_param"
    assert cfg.as_dict() == before


def test_an_exclusive_bound_is_rejected_exactly_at_the_bound():
    for p in rg.Config.params():
        if p.min_exclusive and math.isfinite(p.min_value) and p.kind == rg.ParamKind.REAL:
            with pytest.raises(rg.Error):
                rg.Config().set(p.name, p.min_value)
            break
    else:
        pytest.fail("no parameter with an exclusive lower bound")


def test_unknown_names_and_cross_checks_raise():
    with pytest.raises(rg.Error) as e:
        rg.Config().set("no_such_parameter", 1.0)
    assert e.value.status == rg.Status.ERR_UNKNOWN_PARAMETER and "no_such_parameter" in e.value.message
    with pytest.raises(rg.Error) as e:
        rg.Config.param("no_such_parameter")
    assert e.value.status == rg.Status.ERR_UNKNOWN_PARAMETER
    cfg = rg.Config(d_min_m=0.3, d_max_m=0.2)
    with pytest.raises(rg.Error) as e:
        cfg.validate()
    assert "d_min_m" in e.value.message or "d_max_m" in e.value.message


def test_enum_parameters_take_a_member_or_its_name_and_refuse_other_values():
    cfg = rg.Config()
    assert cfg.law == rg.ControlLaw.OURS and cfg.obstacle_distance == rg.ObstacleDistance.WAYPOINT
    assert rg.Config.param("law").kind == rg.ParamKind.ENUM
    cfg.set("law", rg.ControlLaw.VS)
    assert cfg.law == rg.ControlLaw.VS and cfg.get("law") == 2.0
    cfg.set("law", "pij")
    assert cfg.law == rg.ControlLaw.PIJ
    cfg.set("obstacle_distance", "free_arc")
    assert cfg.obstacle_distance == rg.ObstacleDistance.FREE_ARC
    with pytest.raises(ValueError) as bad:
        cfg.set("law", "fastest")
    # The message lists every valid value, by name and number, from the enum itself.
    for member in rg.ControlLaw:
        assert f"{member.name.lower()!r} ({member.value})" in str(bad.value)
    with pytest.raises(ValueError, match="'waypoint' \\(0\\), 'free_arc' \\(1\\)"):
        rg.Config(obstacle_distance="nearest")
    assert rg.Config(law="vs").law == rg.ControlLaw.VS
    with pytest.raises(rg.Error) as e:
        cfg.set("law", 4)
    assert e.value.message.startswith("law = 4 is out of range [0, 3]")
    cfg.law = 7  # a raw field write is checked where the config is used
    with pytest.raises(rg.Error):
        cfg.validate()
    cfg.law = rg.ControlLaw.PIJ
    rg.Controller(rg.Model.panda(), cfg)


def test_a_boolean_byte_other_than_0_or_1_is_refused_naming_the_field():
    """rg_config's booleans are C-safe uint8_t: the binding refuses anything but True/False/0/1, and a raw
    byte of 2 written past it is refused by the library, naming the field."""
    import ctypes

    from reactive_grasp import _abi

    cfg = rg.Config()
    with pytest.raises(ValueError, match="pick_enabled"):
        cfg.pick_enabled = 2
    cfg.pick_enabled = False
    assert cfg.pick_enabled is False
    for byte in (2, 0x80, 0xFF):
        raw = _abi.rg_config()
        assert rg.library().rg_config_init(ctypes.byref(raw)) == 0
        raw.virtual_orientation = byte
        assert rg.library().rg_config_validate(ctypes.byref(raw)) == rg.Status.ERR_INVALID_CONFIG
        assert rg.library().rg_last_error().decode() == f"virtual_orientation = {byte} is not a bool (0 or 1)"


def test_a_gripper_boolean_other_than_0_or_1_is_refused_naming_the_field():
    import ctypes

    from reactive_grasp import _abi

    lib = rg.library()
    model, ctl = ctypes.c_void_p(), ctypes.c_void_p()
    assert lib.rg_model_new_panda(ctypes.byref(model)) == 0
    assert lib.rg_controller_new(model, None, ctypes.byref(ctl)) == 0
    try:
        for byte in (0x02, 0x80):
            s = _abi.rg_gripper_state(0.0, 0.05, 0, byte)
            assert lib.rg_controller_set_gripper_state(ctl, ctypes.byref(s)) == rg.Status.ERR_OUT_OF_RANGE
            assert b"rg_gripper_state.holding" in lib.rg_controller_last_error(ctl)
        s = _abi.rg_gripper_state(0.0, 0.05, 0, 1)
        assert lib.rg_controller_set_gripper_state(ctl, ctypes.byref(s)) == 0
    finally:
        lib.rg_controller_free(ctl)
        lib.rg_model_free(model)
