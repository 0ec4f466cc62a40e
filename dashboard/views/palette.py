"""The project's one colour table (plain data: the pure schematic modules use it without bokeh)."""

#: Time traces: one colour per body (kept for views that colour by body, e.g. the schematic's captions).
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
#: The two compared sides, wherever a plot draws one line per side: A blue (solid), B red (dashed).
SLOT_COLORS = {"A": "#1f5fbf", "B": "#d62728"}
#: Shades of each side's colour, dark to light, for plots with several outputs per side (wheels 1-3,
#: tires 1-3, leaf springs 2-3): every shade of A is a blue, every shade of B a red, and the three of a
#: side differ in lightness enough to tell apart on a projector (the middle one is SLOT_COLORS).
SLOT_SHADES = {
    "A": ("#0b2e6e", "#1f5fbf", "#5ea3ec"),
    "B": ("#7c0a0a", "#d62728", "#f2877b"),
}
#: Road inputs (the same for both sides): neutral greys and browns, never blue or red.
ROAD_COLORS = ("#404040", "#8c6d31", "#9c9c9c")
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


def slot_color(slot: str, index: int = 0, count: int = 1) -> str:
    """Colour of line ``index`` of ``count`` lines of side ``slot`` ("A" or "B") in one plot.

    One line: the side's colour; two: its darkest and lightest shade; three: dark, middle, light.
    """
    shades = SLOT_SHADES[slot]
    if count <= 1:
        return SLOT_COLORS[slot]
    if count == 2:
        return shades[(0, 2)[index]]
    return shades[index % len(shades)]
