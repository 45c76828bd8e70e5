"""The reproduction report (``tdsuspension reproduce``): stages, document, writers."""

from .reproduce import ReproductionResult, reproduce

__all__ = ["reproduce", "ReproductionResult"]
