# No fields: a message whose arrival is the information.
