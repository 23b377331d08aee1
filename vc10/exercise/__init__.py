"""The exercise's contract as data, in one place: ``model`` (the classes), ``lighting`` (the
course's lighting-and-shading exercise, ``LIGHTING``), ``formulas`` (the solution in float64),
``load`` (``--exercise module:NAME``: another week, defined by course staff).

Free of GL and of numpy at import (the formulas import numpy when used), so that every stage can
read it: the renderer, the comparison, the grader and the study.
"""
