"""What a run does: the paper's analyses, the replays beyond it, orbit types, strategy measures."""
