classdef Policy < handle
    %OCEAN_NAV.POLICY A learned policy loaded from ONNX (an OceanNavPolicy handle), released when
    %the object is deleted or cleared. Immutable; agents made from it keep the model.
    %   policy = ocean_nav.Policy('models/policy.onnx');                     % ONNX Runtime
    %   policy = ocean_nav.Policy('models/policy.onnx', 'backend', 'builtin');
    %   policy = ocean_nav.Policy(path, 'runtime_library_path', '/path/to/libonnxruntime.so');
    %ONNX Runtime is otherwise found through ORT_DYLIB_PATH or the system's library path.

    properties (SetAccess = private)
        Pointer     % lib.pointer to the OceanNavPolicy
        Info        % OceanNavPolicyInfo: patch_size, num_actions, history_length, dt_s, speed_mps, ...
        TurnRates   % the K actions' turn rates (rad/s)
    end

    methods
        function obj = Policy(path, varargin)
            ocean_nav.load();
            out = libstruct('OceanNavPolicyOptions');
            status = calllib('ocean_nav', 'ocean_nav_policy_options_default', out);
            ocean_nav.check(status, 'ocean_nav_policy_options_default');
            options = get(out);
            for k = 1:2:numel(varargin)
                switch lower(varargin{k})
                    case 'backend'
                        code = find(strcmpi(varargin{k + 1}, {'onnx_runtime', 'builtin'})) - 1;
                        if isempty(code)
                            error('ocean_nav:INVALID_ARGUMENT', 'backend is ''onnx_runtime'' or ''builtin''');
                        end
                        options.backend = int32(code);
                    case 'runtime_library_path'
                        options.runtime_library_path = char(varargin{k + 1});
                    case 'intra_op_threads'
                        options.intra_op_threads = int32(varargin{k + 1});
                    otherwise
                        error('ocean_nav:INVALID_ARGUMENT', 'no policy option ''%s''', varargin{k});
                end
            end
            handle = libpointer('voidPtrPtr');
            status = calllib('ocean_nav', 'ocean_nav_policy_load', char(path), options, handle);
            ocean_nav.check(status, 'ocean_nav_policy_load');
            obj.Pointer = handle.Value;
            info = libstruct('OceanNavPolicyInfo');
            needed = libpointer('uint64Ptr', uint64(0));
            status = calllib('ocean_nav', 'ocean_nav_policy_info', obj.Pointer, info, [], uint64(0), needed);
            if status ~= 3                                   % BUFFER_TOO_SMALL: K is known now
                ocean_nav.check(status, 'ocean_nav_policy_info');
            end
            k = double(needed.Value);
            rates = libpointer('doublePtr', zeros(1, k));
            status = calllib('ocean_nav', 'ocean_nav_policy_info', obj.Pointer, info, rates, uint64(k), needed);
            ocean_nav.check(status, 'ocean_nav_policy_info');
            obj.Info = get(info);
            obj.TurnRates = rates.Value;
        end

        function delete(obj)
            %DELETE Releases the policy (ocean_nav_policy_free).
            if ~isempty(obj.Pointer) && libisloaded('ocean_nav')
                calllib('ocean_nav', 'ocean_nav_policy_free', obj.Pointer);
            end
            obj.Pointer = [];
        end
    end
end
