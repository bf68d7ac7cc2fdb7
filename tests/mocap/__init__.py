"""Tests of dmpbank.mocap."""
