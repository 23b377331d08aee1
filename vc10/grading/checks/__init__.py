"""The grader's tests (Gradescope's "tests"), one module each, every one graded on a
:class:`~vc10.grading.workbench.Workbench` and never through the grader:

- ``phong`` (task 1: the student's function on the probe's inputs, and its causes),
- ``rendered`` (the render technique: the student's region in their own file against the course
  solution's renders), used by ``texture`` (task 2), ``normalmap`` (task 3) and ``reflection``
  (task 4), each with its function-level probe and causes beside it,
- ``tangents`` (task 3's JavaScript: its page run by ``jsrun``, judged by ``jstask`` per triangle
  and by ``jsupload`` by what it uploads),
- ``outside`` (the code outside the task regions) and ``browser`` (a verdict near the tolerance
  drawn again in Chromium).

Which test grades which task is the exercise's data (``Task.test``, ``JSTask.test``): a short
name here, or the dotted path of an exercise's own test module. A task's test is a module with
``grade(bench, regions, task) -> TaskResult``; the JavaScript test has ``begin(bench, sub, js)``
and ``grade(bench, pending)``.
"""
