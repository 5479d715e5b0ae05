os.execute("touch /tmp/lustre_pwned")
return {}
