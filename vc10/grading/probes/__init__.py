"""Function-level probes of the shader tasks' regions: what a student's region computes on
controlled inputs, against the course formula in float64, and which known mistake explains a
difference. Task 1's probe is ``vc10.grading.probe`` (a function); tasks 2-4 are regions inside
``main``, run by ``harness`` with one point per case. Each task's probe is a module of its own:
``texture`` (2), ``normalmap`` (3), ``reflection`` (4), ``phong`` (task 1's causes).
"""
