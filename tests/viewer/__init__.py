"""The Rerun viewer: recordings read back against their traces, and a headless render."""
