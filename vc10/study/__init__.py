"""How right the renderer is and at what cost: ``analytic`` (the analytic spheres), ``raycast``
(the float64 ray caster), ``extremes`` (GLSL float32 at the numerical edges), ``variants``
(wrong renders a tolerance must fail), ``parity`` (vc10 against Chromium's WebGL).
"""
