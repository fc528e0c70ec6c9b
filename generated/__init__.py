"""Generated numba kernels, one module per geometry spec.

GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.
Template: derive/templates/init.py.jinja
"""

#: model name -> (module name, title)
MODELS = {
    "three-link": ("three_link", "Three-link hind leg: tibia + femur + coxa-to-body link held by friction"),
    "two-link": ("two_link", "Two-link hind leg: tibia + femur, body mass at the femur\u0027s end"),
}

__all__ = ["MODELS"]
