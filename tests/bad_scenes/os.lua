-- expect: os.lua:2:
os.execute("touch /tmp/lustre_pwned")
return {}
