"""The autograder: a student's submission -> per-task verdicts -> results.json.

``submission`` (what was handed in), ``tasks`` (the regions in a student's file and the
splicing), ``probe`` (the function-level Phong test), ``jstask`` (the JavaScript tangent task in
V8), ``webgl`` (WebGL 1 checks), ``grader`` (verdicts), ``rubric`` and ``presets`` (what counts),
``sandbox`` (the child process with its limits), ``autograde`` and ``gradescope`` (results.json).
"""
