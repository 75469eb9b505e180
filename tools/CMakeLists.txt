# targets added below
