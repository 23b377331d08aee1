"""Running untrusted code: the grading child's process, limits and account (``process``,
``accounts``), stopping and time limits that count the grader's running time (``stopping``), the
V8 child that runs a student's JavaScript (``pageloop``), and what is checked before anyone is
graded (``preflight``). What the grading child does is ``vc10.grading.child``'s."""
