function v = abi_version()
%OCEAN_NAV.ABI_VERSION The [MAJOR MINOR] version of the C ABI this binding was written for.
%ABI evolution (the header's conventions): option and info structs start with struct_size and
%grow only by appending fields; each growth bumps MINOR (checked by ocean_nav.init); the
%gateway checks its compiled struct sizes against the library (ocean_nav.struct_size).
v = [0 3];
end
