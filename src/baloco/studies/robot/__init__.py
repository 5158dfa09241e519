"""Whole-body studies on robot models: the plans executed by Romeo's whole-body IK (:mod:`.whole_body`), for
``results.md`` and for the IK timing of ``baloco bench``."""
