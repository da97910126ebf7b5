ahhhhh this is a not an xml file and will create all sorts of errors ahhhh
