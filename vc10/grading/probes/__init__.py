"""Function-level harnesses: a student's region run on controlled inputs, one point per case.

``function`` runs a function the region defines (task 1's ``computeDiffuseSpecIntens``) over a
grid of inputs; ``harness`` runs a region inside ``main`` with its varyings and textures set per
case. What each task's probe asks and which known mistake explains a difference is the test's
own (``vc10.grading.checks``: ``phong``, ``texture``, ``normalmap``, ``reflection``).
"""
