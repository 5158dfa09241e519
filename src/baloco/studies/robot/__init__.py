"""Whole-body studies on robot models: the plans executed by Romeo's whole-body IK (:mod:`.whole_body`), the
whole-body section of ``results.md``."""
