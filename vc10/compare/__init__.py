"""Frames against references: ``metrics`` (a comparison record from two frames), ``tolerance``
(what passes), ``artifacts`` and ``report`` (what a failure leaves behind), ``references`` (the
stored reference images) and ``pytest_plugin`` (the fixture). No module here creates a context.
"""
