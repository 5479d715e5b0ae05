local x = nil + 1
return {}
