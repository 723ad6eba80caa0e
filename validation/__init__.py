"""Validation against the thesis's experiments (chapter 6): the reported means
(:mod:`producedem.validation.experiments`) and the ``producedem validate`` report
(:mod:`producedem.validation.report`)."""
