"""Generated numba kernels, one module per geometry spec.

GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.
Template: derive/templates/init.py.jinja
"""

#: model name -> (module name, title)
MODELS = {
    'three-link': ('three_link', 'Three-link hind leg: tibia + femur + coxa-to-body link held by friction'),
    'three-link-printed': ('three_link_printed', "Three-link hind leg with the mass placement of the thesis's printed coefficients"),
    'two-link': ('two_link', "Two-link hind leg: tibia + femur, body mass at the femur's end"),
}

#: variant name -> the model it is a documented variant of (not in the default model list)
VARIANTS = {
    'three-link-printed': 'three-link',
}

__all__ = ["MODELS", "VARIANTS"]
