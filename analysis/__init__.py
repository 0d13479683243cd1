"""Figures and statistics from eval.csv files alone: pandas and matplotlib, never torch."""
