"""The ctypes declarations equal include/reactive_grasp.h: struct fields (names, order, types, array
lengths), sizeof where the ABI checks it (rg_config.struct_size), and every exported function."""

import ctypes
import re

import reactive_grasp as rg
from reactive_grasp import _abi

from conftest import HEADER

C_TYPES = {
    "size_t": ctypes.c_size_t,
    "double": ctypes.c_double,
    "uint8_t": ctypes.c_uint8,
    "int32_t": ctypes.c_int32,
    "uint32_t": ctypes.c_uint32,
    # enums: int32_t typedefs before C23
    "rg_phase": ctypes.c_int32,
    "rg_stop_reason": ctypes.c_int32,
    "rg_status": ctypes.c_int32,
    "rg_stream_state": ctypes.c_int32,
    "rg_param_kind": ctypes.c_int32,
    "rg_control_law": ctypes.c_int32,
    "rg_obstacle_distance": ctypes.c_int32,
    "rg_gripper_command": ctypes.c_int32,
    "const char *": ctypes.c_char_p,
    "const double *": ctypes.POINTER(ctypes.c_double),
}


def header_text():
    text = HEADER.read_text()
    return re.sub(r"//[^\n]*|/\*.*?\*/", "", text, flags=re.S)


def header_defines():
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"#define\s+(RG_\w+)\s+(\d+)\s*$", HEADER.read_text(), re.M)}


def header_structs():
    structs = {}
    for m in re.finditer(r"typedef struct (\w+) \{(.*?)\} (\w+);", header_text(), re.S):
        assert m.group(1) == m.group(3)
        fields = []
        for decl in m.group(2).split(";"):
            decl = " ".join(decl.split())
            if not decl:
                continue
            f = re.fullmatch(r"(const char \*|const double \*|struct \w+|\w+) ?(\w+)(?:\[(\w+)\])?", decl)
            assert f, f"unparsed field declaration {decl!r} in {m.group(1)}"
            fields.append(f.groups())
        structs[m.group(1)] = fields
    return structs


def test_the_header_parses_into_the_structs_we_expect():
    # Guards the parser itself: a regex that matched nothing would make the other tests vacuous.
    structs = header_structs()
    assert {"rg_config", "rg_planner_output", "rg_joint_desc", "rg_joint_limits", "rg_cycle_input"} <= set(structs)
    assert ("rg_gripper_state", "gripper_state", None) in structs["rg_cycle_input"]
    assert len(structs["rg_config"]) > 30


def test_every_struct_matches_field_by_field():
    rg.library()  # declares rg_config from the library's own table
    defines = header_defines()
    structs = header_structs()
    assert set(structs) == set(_abi.STRUCTS), "a struct was added to or removed from the header"
    for name, fields in structs.items():
        py = _abi.STRUCTS[name]._fields_
        assert [f[1] for f in fields] == [p[0] for p in py], f"{name}: field names/order differ"
        for (ctype, fname, length), (pname, ptype) in zip(fields, py):
            struct = ctype.removeprefix("struct ")
            base = _abi.STRUCTS[struct] if struct in _abi.STRUCTS else C_TYPES[ctype]
            if length is None:
                assert ptype is base, f"{name}.{fname}: {ctype} declared as {ptype}"
            else:
                n = int(length) if length.isdigit() else defines[length]
                assert issubclass(ptype, ctypes.Array), f"{name}.{fname}: not an array"
                assert ptype._type_ is base and ptype._length_ == n, f"{name}.{fname}: {ctype}[{n}] differs"


def test_constants_match_the_header():
    for k, v in header_defines().items():
        assert getattr(_abi, k) == v, k


def test_sizeof_rg_config_is_the_library_s():
    c = _abi.rg_config()
    assert rg.library().rg_config_init(ctypes.byref(c)) == 0
    assert c.struct_size == ctypes.sizeof(_abi.rg_config)


def test_sizeof_rg_cycle_input_is_the_library_s():
    # Into a buffer larger than any layout first: a ctypes struct smaller than the library's must not
    # be overrun by the init that measures it.
    probe = ctypes.create_string_buffer(4096)
    lib = rg.library()
    assert lib.rg_cycle_input_init(ctypes.cast(probe, ctypes.POINTER(_abi.rg_cycle_input))) == 0
    assert ctypes.c_size_t.from_buffer(probe).value == ctypes.sizeof(_abi.rg_cycle_input)


def test_every_exported_function_is_declared_with_its_arity():
    decls = {}
    for m in re.finditer(r"\b(rg_\w+)\(([^()]*)\);", header_text()):
        args = [a for a in " ".join(m.group(2).split()).split(",") if a.strip() and a.strip() != "void"]
        decls[m.group(1)] = len(args)
    assert len(decls) > 30
    assert set(decls) == set(_abi.FUNCTIONS)
    for name, n in decls.items():
        assert len(_abi.FUNCTIONS[name][1]) == n, name


ENUMS = {
    "rg_status": (rg.Status, "RG_"),
    "rg_phase": (rg.Phase, "RG_PHASE_"),
    "rg_stop_reason": (rg.StopReason, "RG_STOP_"),
    "rg_stream_state": (rg.StreamState, "RG_STREAM_"),
    "rg_param_kind": (rg.ParamKind, "RG_PARAM_"),
}


def header_enums():
    enums = {}
    for m in re.finditer(r"enum (\w+)\s*(?:#if.*?#endif[^\n]*\n)?\s*\{(.*?)\};", header_text(), re.S):
        enums[m.group(1)] = {k: int(v) for k, v in re.findall(r"(\w+)\s*=\s*(\d+)", m.group(2))}
    return enums


def test_every_enum_matches_value_by_value():
    enums = header_enums()
    assert set(ENUMS) <= set(enums) and len(enums["rg_status"]) >= 16
    for name, (cls, prefix) in ENUMS.items():
        assert {prefix + m.name: m.value for m in cls} == enums[name], name
