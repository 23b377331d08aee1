"""The renderer: scene description -> CPU assets -> GPU resources -> frame.

``context`` (the one place an EGL context is made), ``scene`` and ``transforms`` (plain data and
the course's matrices), ``mesh`` and ``images`` (numpy in, numpy out), ``shaders`` (reading,
compiling, diagnostics), ``gpu`` (resources built on first use), ``render`` (the passes, one
readback). Nothing here imports from grading, compare, study or browser.
"""
