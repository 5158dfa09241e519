"""Whole-body studies on robot models: the plans executed by Romeo's whole-body IK (:mod:`.whole_body`) and
simulated in MuJoCo (:mod:`.physics`), the whole-body and physics sections of ``results.md``."""
