"""The student's report: one self-contained HTML page per graded hand-in (``--report``), a
Jinja2 template with autoescaping (``templates/report.html.j2``) filled from the grading child's
outcome and results.json (:mod:`vc10.grading.report.student`)."""
