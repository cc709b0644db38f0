"""JSON Schemas (draft 2020-12) of the daemon's payloads, as printed in docs/protocol.md
(a test checks the two agree, and that the daemon's replies validate)."""

from __future__ import annotations

from typing import Any

from placebot.devices.arm_protocol import POSE_SCHEMA
from placebot.service.protocol import ANY_GRASP, ERROR_CODES, MAX_EXCLUDED, MAX_REQUEST_ID_CHARS

OUTCOMES: tuple[str, ...] = ("ranked", "verified", "no_verified_placement", "planned", "placed")
STATUS_STATES: tuple[str, ...] = ("starting", "idle", "working", "stopping")
STAGES: tuple[str, ...] = ("perceive", "rank", "verify", "plan", "execute")
TIMING_KEYS: tuple[str, ...] = (
    "queue_s",
    "rank_s",
    "verify_s",
    "plan_s",
    "execute_s",
    "to_planning_s",
    "to_first_trajectory_s",
    "total_s",
)

_NUM = {"type": "number"}
_TIME = {"type": ["number", "null"], "minimum": 0}
_VERIFY = {
    "type": ["object", "null"],
    "additionalProperties": False,
    "required": ["stable", "preferred", "moved_m", "turned_deg"],
    "properties": {
        "stable": {"type": "boolean"},
        "preferred": {"type": "boolean"},
        "moved_m": {**_NUM, "description": "how far the centre of mass moved in simulation [m]"},
        "turned_deg": {**_NUM, "description": "how far the object turned in simulation [deg]"},
    },
}
_CANDIDATE_PROPS = {
    "rank": {"type": "integer", "minimum": 1},
    "candidate": {"type": "integer", "minimum": 0},
    "score": _NUM,
    "T_area_object": POSE_SCHEMA,
    "verify": _VERIFY,
}
TIMINGS_SCHEMA: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": list(TIMING_KEYS),
    "description": "seconds; null for a stage that did not run. to_planning_s and to_first_trajectory_s count "
    "from the request's arrival",
    "properties": {k: _TIME for k in TIMING_KEYS},
}

PLACE_REQUEST_SCHEMA: dict[str, Any] = {
    "title": "place request",
    "type": "object",
    "additionalProperties": False,
    "required": ["object", "area"],
    "properties": {
        "request_id": {
            "type": "string",
            "minLength": 1,
            "maxLength": MAX_REQUEST_ID_CHARS,
            "description": "echoed in the reply; the daemon makes one (auto-N) when absent",
        },
        "object": {"type": "string", "description": "an object name (placebot shapes list)"},
        "area": {"type": "string", "description": "a configured area name ([areas.NAME])"},
        "top_k": {
            "type": "integer",
            "minimum": 1,
            "description": "how many to rank and verify (default ranking.default_top_k, at most ranking.max_top_k)",
        },
        "verify": {"type": "boolean", "description": "simulate the top_k in PyBullet (default verify.default)"},
        "execute": {"type": "boolean", "description": "plan and carry out the placement (default false)"},
        "plan": {
            "type": "boolean",
            "description": "plan the place motion (default: as execute); with execute false, "
            "the reply has the plan and nothing moves",
        },
        "grasp": {
            "type": "string",
            "minLength": 1,
            "description": f"the grasp the object is held in (default: its own, the first of placebot shapes "
            f"grasps OBJECT), or {ANY_GRASP!r} to let the planner choose (plan true, execute "
            f"false only)",
        },
        "T_base_area": {
            **POSE_SCHEMA,
            "description": "the area's pose in the base frame, overriding the configured one",
        },
        "exclude_candidates": {
            "type": "array",
            "items": {"type": "integer", "minimum": 0},
            "maxItems": MAX_EXCLUDED,
            "uniqueItems": True,
            "description": "candidate indices (as in a reply's candidates) to leave out of the "
            "ranking, e.g. placements already tried",
        },
        "perceive": {
            "type": "boolean",
            "description": "locate the area with the camera around its configured pose (default false; "
            "always for an area with pose_source camera); excludes T_base_area",
        },
    },
}
PLACE_REPLY_SCHEMA: dict[str, Any] = {
    "title": "place reply",
    "type": "object",
    "additionalProperties": False,
    "required": [
        "request_id",
        "object",
        "area",
        "T_base_area",
        "ranking",
        "candidates",
        "chosen",
        "outcome",
        "plan",
        "execution",
        "timings_s",
    ],
    "properties": {
        "request_id": {"type": "string"},
        "object": {"type": "string"},
        "area": {"type": "string"},
        "T_base_area": POSE_SCHEMA,
        "perception": {
            "description": "what the camera saw of the area (present when it was perceived)",
            "type": "object",
            "additionalProperties": False,
            "required": [
                "area",
                "model",
                "params",
                "fitness",
                "rmse_m",
                "coverage",
                "T_base_area",
                "moved_m",
                "timings_s",
            ],
            "properties": {
                "area": {"type": "string"},
                "model": {"type": "string", "description": "the database model matched"},
                "params": {"type": "object", "description": "the fitted sizing parameter [m]"},
                "fitness": {"type": "number", "description": "share of the segment's points on the model"},
                "rmse_m": {"type": "number"},
                "coverage": {"type": "number", "description": "share of the model's visible surface seen"},
                "T_base_area": POSE_SCHEMA,
                "moved_m": {"type": "number", "description": "distance from the configured pose"},
                "segment_points": {"type": "integer"},
                "frame": {"type": "object"},
                "timings_s": {"type": "object", "additionalProperties": {"type": "number"}},
            },
        },
        "ranking": {
            "type": "object",
            "additionalProperties": False,
            "required": ["method", "scored_by", "num_candidates", "cached", "verified_from_cache"],
            "properties": {
                "method": {"type": "string"},
                "scored_by": {"type": "string"},
                "num_candidates": {"type": "integer", "minimum": 0},
                "cached": {"type": "boolean", "description": "the pair's scored candidates were cached"},
                "verified_from_cache": {
                    "type": "integer",
                    "minimum": 0,
                    "description": "verifications taken from the cache (verify.cache) instead of simulated again",
                },
            },
        },
        "candidates": {
            "type": "array",
            "description": "the top_k, best score first",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": list(_CANDIDATE_PROPS),
                "properties": _CANDIDATE_PROPS,
            },
        },
        "chosen": {
            "description": "the best candidate that passed verification (the best one when verify is false); null "
            "when none passed",
            "oneOf": [
                {"type": "null"},
                {
                    "type": "object",
                    "additionalProperties": False,
                    "required": list(_CANDIDATE_PROPS) + ["T_base_object"],
                    "properties": {**_CANDIDATE_PROPS, "T_base_object": POSE_SCHEMA},
                },
            ],
        },
        "outcome": {"enum": list(OUTCOMES)},
        "plan": {
            "description": "the place motion of the chosen candidate; null when plan (or execute) was false",
            "oneOf": [
                {"type": "null"},
                {
                    "type": "object",
                    "additionalProperties": False,
                    "required": ["grasp", "plan_attempts", "q_start_from", "q_start_rad", "summary"],
                    "properties": {
                        "grasp": {"type": "string", "description": "the grasp the motion holds the object in"},
                        "plan_attempts": {
                            "type": "integer",
                            "minimum": 1,
                            "description": "placements tried, best first, until one planned",
                        },
                        "q_start_from": {
                            "enum": ["arm", "start_joints_deg"],
                            "description": "the arm's joints, or planning.start_joints_deg",
                        },
                        "q_start_rad": {"type": "array", "items": _NUM},
                        "summary": {
                            "type": "object",
                            "description": "what the planner reports (the Viper s850 "
                            "planner: grasp, grasp_width_m, release_width_m, duration_s, attempts, "
                            "planning_time_s, insertion_direction, q_final_rad)",
                        },
                    },
                },
            ],
        },
        "execution": {
            "oneOf": [
                {"type": "null"},
                {
                    "type": "object",
                    "additionalProperties": False,
                    "required": ["plan_attempts", "grasp", "steps"],
                    "properties": {
                        "plan_attempts": {"type": "integer", "minimum": 1},
                        "grasp": {"type": "string"},
                        "steps": {
                            "type": "array",
                            "items": {
                                "type": "object",
                                "additionalProperties": False,
                                "required": ["name", "kind", "duration_s"],
                                "properties": {
                                    "name": {"type": "string"},
                                    "kind": {"enum": ["trajectory", "gripper"]},
                                    "trajectory_id": {"type": "string"},
                                    "duration_s": _NUM,
                                },
                            },
                        },
                    },
                },
            ],
        },
        "timings_s": TIMINGS_SCHEMA,
    },
}
ERROR_REPLY_SCHEMA: dict[str, Any] = {
    "title": "error reply",
    "type": "object",
    "additionalProperties": False,
    "required": ["request_id", "error"],
    "properties": {
        "request_id": {"type": ["string", "null"], "description": "null when the request could not be parsed"},
        "error": {
            "type": "object",
            "additionalProperties": False,
            "required": ["code", "message"],
            "properties": {"code": {"enum": list(ERROR_CODES)}, "message": {"type": "string"}},
        },
        "timings_s": TIMINGS_SCHEMA,
    },
}
STATUS_SCHEMA: dict[str, Any] = {
    "title": "daemon status",
    "type": "object",
    "additionalProperties": False,
    "required": ["stamp_s", "state", "stage", "in_flight", "queue_length", "queue_size", "served", "arm", "uptime_s"],
    "properties": {
        "stamp_s": {**_NUM, "description": "UNIX time [s]"},
        "state": {"enum": list(STATUS_STATES)},
        "stage": {"enum": [*STAGES, None], "description": "the stage of the request in flight"},
        "in_flight": {"type": ["string", "null"], "description": "its request_id"},
        "queue_length": {"type": "integer", "minimum": 0},
        "queue_size": {"type": "integer", "minimum": 1},
        "served": {"type": "integer", "minimum": 0, "description": "replies sent since start"},
        "arm": {"enum": ["none", "alive", "lost"]},
        "uptime_s": {"type": "number", "minimum": 0},
    },
}
STOP_REQUEST_SCHEMA: dict[str, Any] = {
    "title": "stop",
    "type": "object",
    "additionalProperties": False,
    "properties": {"reason": {"type": "string"}},
    "description": "any put on the stop key stops, whatever its payload; this is the documented form",
}

SERVICE_SCHEMAS: dict[str, dict[str, Any]] = {
    "place_request": PLACE_REQUEST_SCHEMA,
    "place_reply": PLACE_REPLY_SCHEMA,
    "error_reply": ERROR_REPLY_SCHEMA,
    "status": STATUS_SCHEMA,
    "stop": STOP_REQUEST_SCHEMA,
}
