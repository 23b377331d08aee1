"""A class at once: ``batch`` grades an export of many hand-ins (resumable, one warm fork server),
``classbook`` writes summary.csv / summary.json and the Moodle grading worksheet, ``overview``
the class overview page."""
