"""Vibroacoustic chain (placeholder)."""
