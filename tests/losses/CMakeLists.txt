# tests for losses/ are added here
