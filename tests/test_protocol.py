"""The place request, its error codes and the JSON Schemas of docs/protocol.md (pure; no Zenoh)."""

import json
import re
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from placebot.devices.arm import JointState
from placebot.devices.arm_protocol import (
    ARM_SCHEMAS,
    NODE_ERROR_CODES,
    ArmKeys,
    decode_gripper_reply,
    decode_joint_state,
    decode_trajectory_reply,
    decode_trajectory_request,
    decode_trajectory_status,
    encode_joint_state,
    encode_trajectory_request,
    node_error,
)
from placebot.devices.camera_protocol import CAMERA_SCHEMAS
from placebot.devices.errors import ArmProtocolError, TrajectoryFormatError
from placebot.devices.trajectory import JointTrajectory
from placebot.io.json_payload import PayloadError, dumps, loads
from placebot.service.errors import RequestError
from placebot.service.keys import ServiceKeys
from placebot.service.protocol import ERROR_CODES, RequestLimits, error_reply, parse_place_request
from placebot.service.schemas import ERROR_REPLY_SCHEMA, PLACE_REQUEST_SCHEMA, SERVICE_SCHEMAS
from placebot.shapes.registry import OBJECT_NAMES

DOC = Path(__file__).resolve().parents[1] / "docs" / "protocol.md"
LIMITS = RequestLimits(objects=OBJECT_NAMES, areas=("flat", "stemware-holder"), max_bytes=1024, max_top_k=10)


def parse(obj):
    return parse_place_request(obj if isinstance(obj, bytes) else json.dumps(obj).encode(), LIMITS)


def refused(payload) -> RequestError:
    with pytest.raises(RequestError) as e:
        parse(payload)
    return e.value


def test_a_minimal_request_gets_the_defaults():
    r = parse({"object": "martini", "area": "stemware-holder"})
    assert (r.object, r.area, r.top_k, r.verify, r.execute, r.T_base_area) == (
        "martini",
        "stemware-holder",
        5,
        True,
        False,
        None,
    )
    assert re.fullmatch(r"auto-\d+", r.request_id)
    full = parse(
        {
            "request_id": "r-1",
            "object": "plate",
            "area": "flat",
            "top_k": 10,
            "verify": False,
            "execute": True,
            "T_base_area": np.eye(4).tolist(),
        }
    )
    assert (full.request_id, full.top_k, full.verify, full.execute) == ("r-1", 10, False, True)
    assert np.array_equal(full.T_base_area, np.eye(4))
    jsonschema.validate(full.to_json(), PLACE_REQUEST_SCHEMA)


@pytest.mark.parametrize(
    "payload,code,message",
    [
        (
            b"{",
            "bad_json",
            r"the payload is not JSON: Expecting property name enclosed in double quotes at line 1 column 2",
        ),
        (b"\xc3\x28", "bad_json", r"the payload is not UTF-8 text \(byte 0\)"),
        (b"  ", "bad_json", "the request is empty"),
        (b'"martini"', "bad_request", "the request must be a JSON object, got a string"),
        (b'{"object": "plate", "object": "mug", "area": "flat"}', "bad_request", "the key 'object' appears twice"),
        (b"x" * 1025, "payload_too_large", r"the request is 1025 bytes; the limit is 1024 bytes"),
    ],
)
def test_unparsable_requests(payload, code, message):
    e = refused(payload)
    assert e.code == code and e.request_id is None
    assert re.search(message, e.message), e.message


@pytest.mark.parametrize(
    "fields,code,message",
    [
        (
            {"objekt": "plate"},
            "bad_request",
            "unknown field\\(s\\) 'objekt'; accepted fields: 'request_id', 'object', 'area', 'top_k', 'verify', 'execute', 'plan', 'grasp', 'T_base_area'",
        ),
        ({"object": None}, "bad_request", "object must be a string, got null"),
        ({"area": ["flat"]}, "bad_request", "area must be a string, got an array"),
        (
            {"object": "teapot"},
            "unknown_object",
            "unknown object 'teapot'; valid objects: 'plate', 'mug', 'martini', 'bowl', 'candy-cane', 'disc', 'spoon', 'tuning-fork'",
        ),
        ({"area": "attic"}, "unknown_area", "unknown area 'attic'; configured areas: 'flat', 'stemware-holder'"),
        ({"top_k": 11}, "bad_request", r"top_k must be an integer in \[1, 10\], got an integer 11"),
        ({"top_k": 2.0}, "bad_request", r"top_k must be an integer in \[1, 10\], got a number 2.0"),
        ({"top_k": True}, "bad_request", r"top_k must be an integer in \[1, 10\], got a boolean True"),
        ({"verify": 1}, "bad_request", "verify must be true or false, got an integer 1"),
        (
            {"T_base_area": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
            "bad_request",
            "T_base_area must be a 4x4 array of numbers",
        ),
        (
            {"T_base_area": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]},
            "bad_pose",
            r"T_base_area last row is \[0.0, 0.0, 1.0, 1.0\]; expected \[0, 0, 0, 1\]",
        ),
    ],
)
def test_invalid_fields_name_the_field_and_echo_the_id(fields, code, message):
    req = {"request_id": "id-7", "object": "plate", "area": "flat"} | fields
    e = refused(req)
    assert e.code == code and e.request_id == "id-7"
    assert re.search(message, e.message), e.message
    reply = error_reply(e.code, e.message, e.request_id)
    jsonschema.validate(reply, ERROR_REPLY_SCHEMA)
    # the schema agrees that the request is invalid (names and ranges aside, which it cannot know)
    if code in ("bad_request", "bad_pose") and "T_base_area" not in fields and "top_k" not in fields:
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(req, PLACE_REQUEST_SCHEMA)


@pytest.mark.parametrize(
    "text,field",
    [
        (b'{"request_id": "n", "object": "plate", "area": "flat", "top_k": NaN}', "top_k"),
        (b'{"request_id": "n", "object": "plate", "area": "flat", "top_k": -Infinity}', "top_k"),
        (b'{"request_id": "n", "object": "plate", "area": "flat", "top_k": 1e999}', "top_k"),
        (
            b'{"request_id": "n", "object": "plate", "area": "flat", "T_base_area": [[NaN,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}',
            "T_base_area",
        ),
    ],
)
def test_non_finite_numbers(text, field):
    e = refused(text)
    assert e.code == "non_finite" and e.request_id == "n"
    assert e.message == f"{field} holds NaN or an infinite number; numbers must be finite"


def test_a_missing_request_id_gets_one_and_a_bad_one_is_refused():
    e = refused({"area": "flat"})
    assert e.code == "bad_request" and re.fullmatch(r"auto-\d+", e.request_id)
    assert "misses the field 'object'; required: 'object', 'area'" in e.message
    e = refused({"request_id": 12, "object": "plate", "area": "flat"})
    assert e.code == "bad_request" and e.request_id is None
    assert e.message.startswith("request_id must be a string of 1 to 128 printable characters, got an integer")
    assert refused({"request_id": "", "object": "plate", "area": "flat"}).code == "bad_request"


def test_error_reply_knows_only_documented_codes():
    with pytest.raises(ValueError, match="unknown error code 'oops'; valid: 'bad_json', 'bad_request'"):
        error_reply("oops", "x")
    assert error_reply("busy", "full", "r") == {"request_id": "r", "error": {"code": "busy", "message": "full"}}


def test_strict_json():
    assert loads(b'{"a": [1, 2.5, "\xc3\xa9"]}') == {"a": [1, 2.5, "é"]}
    for bad, kind in (
        (b'{"a": NaN}', "non_finite"),
        (b"[Infinity]", "non_finite"),
        (b"[1e400]", "non_finite"),
        (b'{"a": 1, "a": 1}', "duplicate"),
        (b"[", "json"),
        (b"\xff", "json"),
    ):
        with pytest.raises(PayloadError) as e:
            loads(bad)
        assert e.value.kind == kind, bad
    assert dumps({"x": 1.5, "y": None}) == b'{"x":1.5,"y":null}'
    with pytest.raises(ValueError):
        dumps({"x": float("nan")})


# --- the arm node's payloads ---------------------------------------------------------------
NAMES = tuple(f"joint_{i}" for i in range(1, 7))


def test_arm_payloads_round_trip_and_follow_their_schemas():
    st = JointState(12.5, NAMES, np.arange(6.0) / 10, np.zeros(6), True, "t-1")
    d = encode_joint_state(st)
    jsonschema.validate(d, ARM_SCHEMAS["joint_state"])
    back = decode_joint_state(dumps(d))
    assert (
        back.joint_names == NAMES and np.array_equal(back.position_rad, st.position_rad) and back.trajectory_id == "t-1"
    )
    traj = JointTrajectory(NAMES, [0.0, 0.5, 1.0], np.zeros((3, 6)), np.zeros((3, 6)))
    req = encode_trajectory_request("t-2", traj)
    jsonschema.validate(req, ARM_SCHEMAS["trajectory_request"])
    tid, again = decode_trajectory_request(dumps(req))
    assert tid == "t-2" and again.duration_s == 1.0 and np.array_equal(again.velocity_rad_s, traj.velocity_rad_s)
    ok = {"trajectory_id": "t-2", "accepted": True}
    no = {"trajectory_id": "t-2"} | node_error("busy", "a trajectory is running")
    for r in (ok, no):
        jsonschema.validate(r, ARM_SCHEMAS["trajectory_reply"])
    assert decode_trajectory_reply(dumps(ok)) == (True, "")
    assert decode_trajectory_reply(dumps(no)) == (False, "busy: a trajectory is running")
    status = {"trajectory_id": "t-2", "state": "done", "stamp_s": 1.0, "progress": 1.0}
    jsonschema.validate(status, ARM_SCHEMAS["trajectory_status"])
    assert decode_trajectory_status(dumps(status)) == ("t-2", "done", "", 1.0)
    g = {"state": {"stamp_s": 1.0, "width_m": 0.03, "holding": True, "moving": False}}
    jsonschema.validate(g, ARM_SCHEMAS["gripper_reply"])
    assert decode_gripper_reply(dumps(g)).holding


def test_malformed_arm_payloads():
    with pytest.raises(ArmProtocolError, match="joint state misses the field 'joint_names'"):
        decode_joint_state(b'{"stamp_s": 1}')
    with pytest.raises(
        ArmProtocolError, match=r"position_rad \(2,\) and velocity_rad_s \(6,\) must match 6 joint names"
    ):
        decode_joint_state(
            dumps(
                {
                    "stamp_s": 1,
                    "joint_names": list(NAMES),
                    "position_rad": [0, 0],
                    "velocity_rad_s": [0] * 6,
                    "moving": False,
                }
            )
        )
    with pytest.raises(ArmProtocolError, match="trajectory status state 'flying' is unknown; valid: 'accepted'"):
        decode_trajectory_status(b'{"trajectory_id": "t", "state": "flying", "stamp_s": 0}')
    with pytest.raises(ArmProtocolError, match=r"trajectory request: the payload holds NaN"):
        decode_trajectory_request(b'{"trajectory_id": "t", "trajectory": NaN}')
    with pytest.raises(ArmProtocolError, match="unknown node error code 'oops'"):
        node_error("oops", "x")
    with pytest.raises(TrajectoryFormatError, match="time_from_start_s must start at >= 0 s and increase strictly"):
        JointTrajectory(NAMES, [0.0, 0.0], np.zeros((2, 6)))
    with pytest.raises(
        TrajectoryFormatError, match=r"position_rad must have shape \(2, 6\) \(waypoints x joints\), got \(2, 5\)"
    ):
        JointTrajectory(NAMES, [0.0, 1.0], np.zeros((2, 5)))
    with pytest.raises(TrajectoryFormatError, match="position_rad has non-finite values"):
        JointTrajectory(NAMES, [0.0, 1.0], np.full((2, 6), np.inf))
    with pytest.raises(TrajectoryFormatError, match="joint_names must be distinct non-empty strings"):
        JointTrajectory(("a", "a"), [0.0], np.zeros((1, 2)))


# --- docs/protocol.md ------------------------------------------------------------------------
def _doc_schemas() -> dict:
    text = DOC.read_text()
    return {
        m.group(1): json.loads(m.group(2))
        for m in re.finditer(r"<!-- schema: (\w+) -->\s*```json\n(.*?)```", text, re.DOTALL)
    }


def test_the_document_prints_every_schema_exactly():
    doc = _doc_schemas()
    code = (
        {f"daemon.{k}": v for k, v in SERVICE_SCHEMAS.items()}
        | {f"arm.{k}": v for k, v in ARM_SCHEMAS.items()}
        | {f"camera.{k}": v for k, v in CAMERA_SCHEMAS.items()}
    )
    assert set(doc) == {k.replace(".", "_") for k in code}
    for k, v in code.items():
        assert doc[k.replace(".", "_")] == json.loads(json.dumps(v)), k
        jsonschema.Draft202012Validator.check_schema(v)


def test_the_document_names_every_key_and_error_code():
    text = DOC.read_text()
    for code in list(ERROR_CODES) + list(NODE_ERROR_CODES):
        assert f"| `{code}` |" in text, code
    sk, ak = ServiceKeys("{prefix}"), ArmKeys("{prefix}", "{node}")
    for key in (
        sk.place,
        sk.status,
        sk.stop,
        sk.alive,
        ak.joint_state,
        ak.trajectory,
        ak.trajectory_status,
        ak.stop,
        ak.gripper_command,
        ak.gripper_state,
        ak.alive,
        ak.sim_ground_truth,
        ak.sim_hold,
    ):
        assert f"`{key}`" in text, key


def test_exclude_candidates():
    r = parse({"object": "plate", "area": "flat", "exclude_candidates": [3, 0, 17]})
    assert r.exclude_candidates == (3, 0, 17)
    jsonschema.validate(r.to_json(), PLACE_REQUEST_SCHEMA)
    assert parse({"object": "plate", "area": "flat"}).exclude_candidates == ()
    for bad in ([-1], [1, 1], [True], "3", [1.5]):
        e = refused({"request_id": "x", "object": "plate", "area": "flat", "exclude_candidates": bad})
        assert e.code == "bad_request" and e.request_id == "x"
        assert e.message.startswith("exclude_candidates must be a list of at most 1000 distinct candidate indices")
