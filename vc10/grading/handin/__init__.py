"""Reading hand-ins: what a student handed in (``submission``: a module, a folder or a zip; an
LMS's export of a class, ``exports``), where each task's region lies in their shader
(``regions``), and the exercise's main JavaScript file and its task region (``javascript``).
Nothing here runs any of it."""
