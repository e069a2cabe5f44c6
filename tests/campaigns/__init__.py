"""Campaigns (docs/campaigns.md): the scene families, the baselines, the report, and the campaign
command itself."""
