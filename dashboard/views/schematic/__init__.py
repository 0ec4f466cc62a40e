"""Animated side view of the half truck, drawn to scale from the geometry.

Modules
-------
geometry
    The static drawing of a variant (:func:`drawing`): vertices, their
    kinematic rows over the frame vector, and the shapes.  Pure.
frames
    Time and mode frames, the road under the truck (model.road's
    ``height_at``), the per-frame flags (tire contact, bump stops) and the
    glyph data of one frame.  Pure.
view
    :class:`SchematicView`, the Panel/Bokeh view; ``animate.js`` is its
    browser callback.

The pure functions need no panel and no browser (the tests use them).
"""

from .frames import (
    FLAG_COLUMNS,
    FPS,
    MAX_FRAMES,
    MODE_AMPLITUDE,
    MODE_PHASES,
    N_ROAD_SAMPLES,
    Frames,
    frame_flags,
    glyph_capacity,
    pad_glyph_data,
    frame_label,
    frame_times,
    glyph_data,
    label_of,
    mode_frames,
    mode_index,
    restyle,
    result_drawing,
    schematic_frames,
    time_frames,
    variant_of,
)
from .geometry import GROUPS, ROLES, STATE_COLORS, Drawing, Part, drawing
from .view import ANIMATE_JS, PLAYER_INTERVAL_MS, SchematicView

__all__ = [
    "SchematicView",
    "ANIMATE_JS",
    "Drawing",
    "Part",
    "Frames",
    "drawing",
    "result_drawing",
    "schematic_frames",
    "frame_times",
    "time_frames",
    "mode_frames",
    "mode_index",
    "frame_label",
    "glyph_data",
    "restyle",
    "frame_flags",
    "glyph_capacity",
    "pad_glyph_data",
    "variant_of",
    "label_of",
    "GROUPS",
    "ROLES",
    "STATE_COLORS",
    "FLAG_COLUMNS",
    "FPS",
    "MAX_FRAMES",
    "N_ROAD_SAMPLES",
    "MODE_PHASES",
    "MODE_AMPLITUDE",
    "PLAYER_INTERVAL_MS",
]
