# server/pamhil-keys: the DDS Security CA, governance, identities and
# permissions, a script on openssl (docs/security.md)
pamhil_keys = configure_file(input : 'pamhil-keys.sh', output : 'pamhil-keys', copy : true)
install_data('pamhil-keys.sh', rename : 'pamhil-keys', install_dir : get_option('bindir'),
  install_mode : 'rwxr-xr-x')
