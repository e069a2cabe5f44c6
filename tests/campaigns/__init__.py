"""Campaigns (issue 9): the scene families, the baselines, the report, and the campaign
command itself."""
