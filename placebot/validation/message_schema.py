"""JSON Schemas (draft 2020-12) generated from the wire messages' pydantic models, as
docs/protocol.md prints them: no generated titles on the fields, the model's title on top."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel
from pydantic.json_schema import GenerateJsonSchema

POSE_SCHEMA: dict[str, Any] = {
    "description": "a 4x4 homogeneous rigid transform, row-major nested lists [m]",
    "type": "array",
    "minItems": 4,
    "maxItems": 4,
    "items": {"type": "array", "minItems": 4, "maxItems": 4, "items": {"type": "number"}},
}
"""A pose ``T_a_b`` on the wire."""


class _NoFieldTitles(GenerateJsonSchema):
    def field_title_should_be_set(self, schema: Any) -> bool:
        return False


def message_schema(model: type[BaseModel]) -> dict[str, Any]:
    """The JSON Schema of message ``model`` (its validation side: what a sender may send)."""
    return model.model_json_schema(schema_generator=_NoFieldTitles, mode="validation")
