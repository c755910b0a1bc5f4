function v = abi_version()
%OCEAN_NAV.ABI_VERSION The [MAJOR MINOR] version of the C ABI this binding was written for.
v = [0 1];
end
