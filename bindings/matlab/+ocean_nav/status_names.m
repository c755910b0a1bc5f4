function names = status_names()
%OCEAN_NAV.STATUS_NAMES Names of the OceanNavStatus codes: names{code + 1}. They form the
%error identifiers 'ocean_nav:NAME' of failing calls (e.g. 'ocean_nav:ON_LAND').
ocean_nav.init();
names = ocean_nav_mex('status_names');
end
