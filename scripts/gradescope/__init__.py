"""Gradescope's two files (setup.sh, run_autograder), shipped inside vc10 as ``vc10._gradescope``
so that ``vc10 gradescope build`` can put them in the autograder zip."""
