"""episodic"""
