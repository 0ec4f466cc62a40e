"""The project's one colour table (plain data: the pure schematic modules use it without bokeh)."""

#: Time traces: one colour per body.
BODY_COLORS = {
    "ch": "#1f5fbf",  # chassis: blue shades as in the paper's Fig 6
    "c": "#2ca02c",  # cabin: green
    "s": "#ff7f0e",  # seat: orange
    "w1": "#222222",
    "w2": "#8c564b",
    "w3": "#9467bd",
    "b": "#17becf",
    "road": "#7f7f7f",
}
#: The two compared variants, wherever a plot draws one line per variant.
SLOT_COLORS = {"A": "#1f5fbf", "B": "#d62728"}
#: Parts of the side-view schematic.
PART_COLORS = {
    "seat": "#f28e2b",  # orange
    "cabin": "#4e9a3a",  # green
    "chassis": "#e8a800",  # yellow / amber
    "wheel": "#000000",
    "spring": "#1f5fbf",  # blue
    "damper": "#d62728",  # red
    "beam": "#00d000",  # bright green
    "road": "#404040",
    "ground": "#dcd6c8",
    "pivot": "#1b5e20",
    "fixed": "#8a8a8a",
    "body": "#9e9e9e",
}
