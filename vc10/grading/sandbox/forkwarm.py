"""What every forked grading child would find out for itself, found once by the fork server.

A batch's fork server imports :data:`~vc10.grading.sandbox.process.FORK_SERVER_MODULES`
(``GRADER_MODULES``, then this module) before it forks the first child; each child inherits what
is found here. A prestarted child (a single ``vc10 grade``) does not import it: it asks Node
once anyway, when it starts the page's Node beside its imports. Importing it
finds the Node that runs the tangent test's page and its version (``modulepage.node_path``,
remembered by ``jsdombundle.node_versions``): one start of Node, about 40 ms of CPU and 50 ms
before the page's own Node could start, in every child of a class. The version is the Node's on
disk when the batch started; a Node replaced during a batch is the next batch's. A child that
runs as the sandbox's account (``--user``) asks again: the answer is remembered per account
(``tests/test_batch_imports.py`` counts the version checks a forked child makes: none).
"""

from __future__ import annotations

from vc10.grading.sandbox.modulepage import node_path

try:
    node_path()
except Exception:  # a fork server that raised would grade no one
    pass  # each child looks for itself, and its tangent test says what is wrong
