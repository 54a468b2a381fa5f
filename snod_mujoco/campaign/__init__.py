"""Campaigns: many random encounters of one family, run under several controller variants.

    campaign = load_campaign("scenarios/campaigns/sharp_turn.toml")   # or a shipped name
    for v in campaign.variants: ...                                    # Variant.apply(scenario)
    s = sample(campaign, 37)                                           # s.scenario, s.params
    text = export_toml(s)                                              # an ordinary scenario file

`spec` reads and validates campaign files (its docstring is the file format; `variants` their
[[variants]] tables, `randomize` their [randomize] table), `distributions` the distributions
they declare, `families` the encounter generators (`FAMILIES`, `@family`),
`sampling` sample i and its TOML export. No MuJoCo here: a sample is validated like a scenario
file. Sample i depends on the file's content and i only (`sampling` module docstring).
"""

from __future__ import annotations

from snod_mujoco.core.lazy import lazy_exports

# Each public name and the submodule that defines it. They are imported on first use
# (PEP 562), so that importing a submodule (the `snod` parser imports `cli`) costs only
# that submodule.
_EXPORTS = {
    "Choice": "distributions",
    "Constant": "distributions",
    "Distribution": "distributions",
    "Domain": "distributions",
    "Normal": "distributions",
    "Uniform": "distributions",
    "parse_distribution": "distributions",
    "Draws": "families",
    "FAMILIES": "families",
    "Family": "families",
    "FamilyParam": "families",
    "family": "families",
    "Sample": "sampling",
    "assemble": "sampling",
    "dumps_document": "sampling",  # re-exported from scenario.write
    "export_toml": "sampling",
    "noise_seed": "sampling",
    "sample": "sampling",
    "sample_rng": "sampling",
    "samples": "sampling",
    "Campaign": "spec",
    "Randomized": "randomize",
    "Variant": "variants",
    "campaign_names": "spec",
    "campaigns_dir": "spec",
    "load_campaign": "spec",
    "parse_campaign": "spec",
}


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)


__all__ = [
    "FAMILIES",
    "Campaign",
    "Choice",
    "Constant",
    "Distribution",
    "Domain",
    "Draws",
    "Family",
    "FamilyParam",
    "Normal",
    "Randomized",
    "Sample",
    "Uniform",
    "Variant",
    "assemble",
    "campaign_names",
    "campaigns_dir",
    "dumps_document",
    "export_toml",
    "family",
    "load_campaign",
    "noise_seed",
    "parse_campaign",
    "parse_distribution",
    "sample",
    "sample_rng",
    "samples",
]
