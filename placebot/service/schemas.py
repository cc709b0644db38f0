"""JSON Schemas (draft 2020-12) of the daemon's payloads, as printed in docs/protocol.md
(a test checks the two agree, and that the daemon's replies validate). The place request's is
generated from its model (:mod:`placebot.service.place_request`), the error reply's, the
status's and the stop's from theirs (:mod:`placebot.service.messages`); the place reply's is
still written here (issue 15: to be generated from a model too)."""

from __future__ import annotations

from typing import Any

from placebot.devices.arm_protocol import POSE_SCHEMA
from placebot.service.messages import (
    ERROR_REPLY_SCHEMA,
    OUTCOMES,
    STAGES,
    STATUS_SCHEMA,
    STATUS_STATES,
    STOP_REQUEST_SCHEMA,
    TIMING_KEYS,
    TIMINGS_SCHEMA,
)
from placebot.service.place_request import PLACE_REQUEST_SCHEMA

__all__ = [
    "ERROR_REPLY_SCHEMA",
    "OUTCOMES",
    "PLACE_REPLY_SCHEMA",
    "PLACE_REQUEST_SCHEMA",
    "SERVICE_SCHEMAS",
    "STAGES",
    "STATUS_SCHEMA",
    "STATUS_STATES",
    "STOP_REQUEST_SCHEMA",
    "TIMING_KEYS",
]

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
SERVICE_SCHEMAS: dict[str, dict[str, Any]] = {
    "place_request": PLACE_REQUEST_SCHEMA,
    "place_reply": PLACE_REPLY_SCHEMA,
    "error_reply": ERROR_REPLY_SCHEMA,
    "status": STATUS_SCHEMA,
    "stop": STOP_REQUEST_SCHEMA,
}
