"""Typed stage configs: one dataclass schema per stage, checked as each stage starts.

``typed(cfg, Schema)`` (arl.schema.typed) merges the composed config into the stage's
schema (OmegaConf structured configs): a key the schema lacks, a value of the wrong type
or out of its bounds is one line naming the key and the value, before anything is
written. Plugin sections (encoder, objective, agent, trainer, logger, callbacks,
sensor_params) are open mappings here; their keys and types are their plugin's
signature's (``arl.config.build_plugin``). Values whose valid set lives elsewhere (a
town's presets and routes, installed sensors, weather names, psi's look-ahead) are
checked there, by the stage, before it writes.
"""
