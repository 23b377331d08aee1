"""Where grades go: Gradescope's results.json format (``gradescope``), one hand-in graded in the
sandbox into results.json (``autograde``), and the Gradescope autograder zip (``autograder_zip``)."""
