# filled by the bench issue
