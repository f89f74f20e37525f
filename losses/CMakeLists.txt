# losses/: arrives with the losses issue.
