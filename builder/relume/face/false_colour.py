"""The colour scale an analysis map is drawn in: viridis (perceptually even,
readable by the colour-blind and in grey), as 17 sRGB stops taken from
matplotlib's table and joined linearly. The viewer's shader and legend use the
same stops (web/viewer/false-colour.js; tests/vectors/constants.json carries
them to the JS tests)."""

import numpy as np

STOPS = np.array([
    [0.267, 0.0049, 0.3294], [0.2823, 0.095, 0.4173], [0.2788, 0.1755, 0.4834], [0.259, 0.2515, 0.5247],
    [0.2297, 0.3224, 0.5457], [0.1994, 0.3876, 0.5546], [0.1727, 0.4488, 0.5579], [0.149, 0.5081, 0.5572],
    [0.1276, 0.5669, 0.5506], [0.1206, 0.6258, 0.5335], [0.1579, 0.6838, 0.5017], [0.2461, 0.7389, 0.452],
    [0.3692, 0.7889, 0.3829], [0.516, 0.8312, 0.2943], [0.6785, 0.8637, 0.1895], [0.8456, 0.8873, 0.0997],
    [0.9932, 0.9062, 0.1439],
])


def false_colour(t):
    """(..., 3) float32 sRGB in [0, 1] of ``t`` (any shape), 0 the scale's low end and 1 its
    high end; values outside are clamped."""
    x = np.clip(np.asarray(t, np.float32), 0, 1) * np.float32(len(STOPS) - 1)
    low = np.minimum(x.astype(np.int32), len(STOPS) - 2)
    f = (x - low)[..., None]
    stops = STOPS.astype(np.float32)
    return stops[low] * (1 - f) + stops[low + 1] * f
