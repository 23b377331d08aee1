"""The autograder: a student's hand-in -> per-test verdicts -> results.json, a report, a class.

Roles, from the bottom up (imports run one way: ``tests/test_layout.py`` checks it; the page
docs/pipeline.md draws it):

- ``results``, ``feedback``, ``rubric``, ``presets``, ``webgl``: the record of a grade, the words
  a student reads, what counts, the WebGL 1 source checks;
- ``handin``: reading what was handed in (submissions, exports, the regions of a shader and of
  the main JavaScript file);
- ``sandbox``: running untrusted code (the grading child's limits, stopping, the V8 child, the
  preflight);
- ``probes``: the function-level harnesses;
- ``workbench``: what the tests share (renders, the reference's frames, compiling, V8);
- ``checks``: the tests, one module each;
- ``grader``: the tests combined into one grade; ``child``: the sandboxed process that runs it;
- ``platforms``: results.json, one hand-in in the sandbox, the Gradescope autograder zip;
- ``classroom``: a class (batch, summary and worksheet, overview);
- ``commands``: the command line's grading commands.
"""
